// The CLI's subcommands. Each lives in its own report/cli/cmd_<name>.cpp and registers
// itself on the top-level app; main.cpp calls every add_* once. Commands throw InputError
// for bad input (main prints one line and exits 2) and anything else for internal failures.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace lm::cli {

void add_house_command(CLI::App& app);      // render/scene: the built-in house tour
void add_frames_command(CLI::App& app);     // core/data: video / image folder / poses import
void add_train_command(CLI::App& app);      // core/model: train the VAE
void add_encode_command(CLI::App& app);     // core/model: frames -> latent CSV
void add_decode_command(CLI::App& app);     // core/model: latent points -> PNGs
void add_plan_command(CLI::App& app);       // core/nav: one plan
void add_benchmark_command(CLI::App& app);  // core/nav: random pairs, every planner
void add_figures_command(CLI::App& app);    // render/figures: every figure of a run
void add_report_command(CLI::App& app);     // report: HTML of a run
void add_compare_command(CLI::App& app);    // report: runs side by side
void add_ablation_command(CLI::App& app);   // report: the navigation ablation over runs
void add_demo_command(CLI::App& app);       // report: the whole study on the built-in house
void add_bench_command(CLI::App& app);      // benchmarks: train | plan | render

// The time-contrastive weight of the demo's temporal runs (train --temporal), which
// `bench train` also times against the thesis epoch.
inline constexpr double k_demo_temporal_weight = 50;

// Benchmarks, one per area; each returns one JSON object and prints its table when !json.
// loss "vae-gan" adds thesis and vae-gan epochs side by side (the "vaegan" member).
nlohmann::json bench_train(bool json, const std::string& loss = "bce");
nlohmann::json bench_plan(bool json);
nlohmann::json bench_render_scene(bool json);
nlohmann::json bench_render_figures(bool json);

}  // namespace lm::cli
