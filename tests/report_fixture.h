// Test fixtures for the report and compare tests: a small data set and a run folder written
// by hand to the run-folder schemas (no training, no rendering), with synthetic PNG figures,
// plus a tag-balance checker for the generated HTML.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/common/files.h"
#include "core/common/image.h"
#include "render/gl/png.h"

namespace lm::test {

namespace fs = std::filesystem;

struct FixtureOptions {
    bool poses = true;
    bool floorplan = true;
    int latent = 4;
    double lr = 0.001;
    double loss_offset = 0;        // added to every loss value
    double followable_rate = 0.9;  // of gd-energy in benchmark.json
    int figure_shade = 0;  // added to the fill of every figure (0: identical figures across runs)
    int epochs = 3;        // rows of history.csv; the loss falls by 25 per epoch
};

// A gradient image with a shade, so figures differ visibly between fixtures when asked to.
inline Image8 fixture_image(int width, int height, int shade) {
    Image8 image(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            image.at(x, y, 0) =
                static_cast<std::uint8_t>(std::min(255, x * 250 / std::max(1, width - 1) + shade));
            image.at(x, y, 1) = static_cast<std::uint8_t>(y * 255 / std::max(1, height - 1));
            image.at(x, y, 2) = static_cast<std::uint8_t>(128 + shade % 100);
        }
    return image;
}

inline nlohmann::json fixture_plan(int from, int to, const std::string& method,
                                   const nlohmann::json& case_name, bool poses, double ratio,
                                   bool descent) {
    using nlohmann::json;
    json plan;
    plan["from"] = from;
    plan["to"] = to;
    plan["case"] = case_name;
    plan["method"] = method;
    plan["points"] = 5;
    plan["similarity"] = "euclidean";
    plan["path"] = json::array({{0.0, 0.1}, {0.2, 0.3}, {0.4, 0.5}, {0.6, 0.7}, {0.8, 0.9}});
    plan["route"] = {from, from, 5, 5, to};
    plan["decoded_route"] = plan["route"];
    plan["graph_route"] = nullptr;
    plan["ideal_route"] = {from, 3, 5, 7, to};
    plan["ideal_path"] = plan["path"];
    json m;
    m["distinct_frames"] = 3;
    m["distinct_ideal"] = 5;
    m["distinct_ratio"] = ratio;
    m["distinct_rooms"] = poses ? 2 : 0;
    m["rooms"] = poses ? json{"hall", "kitchen"} : json::array();
    m["step_m"] = poses ? json{0.0, 1.25, 0.0, 2.5} : json::array();
    m["heading_deg"] = poses ? json{0.0, 12.5, 0.0, 95.0} : json::array();
    m["max_step_m"] = poses ? json(2.5) : json(nullptr);
    m["max_heading_deg"] = poses ? json(95.0) : json(nullptr);
    m["followable"] = poses ? json(false) : json(nullptr);
    m["length_m"] = poses ? json(3.75) : json(nullptr);
    m["ideal_length_m"] = poses ? json(3.0) : json(nullptr);
    m["length_ratio"] = poses ? json(1.25) : json(nullptr);
    plan["metrics"] = m;
    plan["distdiff"] = {{"image", {-1.5, -0.5, 0.25}}, {"latent", {-0.2, -0.1, 0.05}}};
    plan["neighbours"] = {{"route_image", {1.0, 2.0}},
                          {"ideal_image", {1.5, 2.5}},
                          {"route_latent", {0.1, 0.2}},
                          {"ideal_latent", {0.15, 0.25}}};
    plan["history"] = descent ? json{{"length", {5.0, 4.0, 3.5}}, {"energy", {9.0, 7.0, 6.5}}}
                              : json{{"length", json::array()}, {"energy", json::array()}};
    plan["seconds"] = 0.4375;
    return plan;
}

// Figures a fixture run's data allows (what `latentmap figures` would write).
inline std::vector<std::string> fixture_figures(const FixtureOptions& o) {
    std::vector<std::string> names = {"loss.png",
                                      "grid-d34.png",
                                      "grid-d12.png",
                                      "samples.png",
                                      "reconstructions.png",
                                      "architecture.png",
                                      "latent-map.png",
                                      "benchmark.png",
                                      "route-case1-gd-length.png",
                                      "route-case1-graph.png",
                                      "route-case1-ideal.png",
                                      "route-case1-reconstructed.png",
                                      "distdiff-case1.png",
                                      "neighbours-image-case1.png",
                                      "neighbours-latent-case1.png",
                                      "convergence-case1.png",
                                      "route-2-9-straight.png",
                                      "route-2-9-ideal.png",
                                      "route-2-9-reconstructed.png",
                                      "distdiff-2-9.png",
                                      "neighbours-image-2-9.png",
                                      "neighbours-latent-2-9.png"};
    if (o.floorplan) names.push_back("floorplan.png");
    if (o.floorplan && o.poses) {
        names.push_back("overlay-case1.png");
        names.push_back("overlay-2-9.png");
    }
    return names;
}

// Writes ROOT/data (12 frames) and ROOT/run; returns the run folder.
inline fs::path make_fixture_run(const fs::path& root, const FixtureOptions& o = {}) {
    using nlohmann::json;
    const fs::path data = root / "data";
    const fs::path run = root / "run";
    const int frames = 12;
    for (int i = 1; i <= frames; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", i);
        write_png(data / "frames" / name, fixture_image(8, 8, i * 20));
    }
    write_json_atomic(
        data / "dataset.json",
        {{"source", {{"kind", "house"}, {"seed", 7}}}, {"size", 8}, {"count", frames}});
    if (o.floorplan)
        write_json_atomic(data / "floorplan.json",
                          {{"rooms",
                            {{{"name", "hall"}, {"polygon", {{0, 0}, {4, 0}, {4, 3}, {0, 3}}}},
                             {{"name", "kitchen"}, {"polygon", {{4, 0}, {8, 0}, {8, 3}, {4, 3}}}}}},
                           {"doors", json::array()},
                           {"walls", json::array()}});
    if (o.poses) {
        std::string csv = "frame,x,y,z,yaw_deg,pitch_deg,room\n";
        for (int i = 1; i <= frames; ++i)
            csv += std::to_string(i) + "," + std::to_string(0.5 * i) + ",1.5,1.6,0,0," +
                   (i < 7 ? "hall" : "kitchen") + "\n";
        write_file_atomic(data / "poses.csv", csv);
    }

    json config = {{"data", fs::absolute(data).string()},
                   {"data_hash", "ab12cd34ef56" + std::to_string(o.latent)},
                   {"model",
                    {{"width", 8},
                     {"height", 8},
                     {"channels", 3},
                     {"filters", 4},
                     {"hidden", 16},
                     {"latent", o.latent},
                     {"dropout", 0.5}}},
                   {"epochs", o.epochs},
                   {"batch", 20},
                   {"optimizer", "rmsprop"},
                   {"lr", o.lr},
                   {"seed", 1},
                   {"threads", 2},
                   {"checkpoint_every", 1}};
    write_json_atomic(run / "config.json", config);
    std::string history = "epoch,loss,reconstruction,kl,seconds\n";
    for (int e = 1; e <= o.epochs; ++e) {
        const double loss = 200.0 - 25.0 * e + o.loss_offset;
        history += std::to_string(e) + "," + std::to_string(loss) + "," +
                   std::to_string(loss - 12.5) + ",12.5,0.75\n";
    }
    write_file_atomic(run / "history.csv", history);
    std::string latent = "frame";
    for (int d = 1; d <= o.latent; ++d) latent += ",mu_" + std::to_string(d);
    for (int d = 1; d <= o.latent; ++d) latent += ",logvar_" + std::to_string(d);
    latent += "\n";
    for (int i = 1; i <= frames; ++i) {
        latent += std::to_string(i);
        for (int d = 0; d < 2 * o.latent; ++d) latent += ",0.5";
        latent += "\n";
    }
    write_file_atomic(run / "latent.csv", latent);
    write_file_atomic(run / "model.lmv", "LMV fixture: not a real checkpoint");
    write_json_atomic(run / "plans" / "1-12-gd-length.json",
                      fixture_plan(1, 12, "gd-length", "case1", o.poses, 0.6, true));
    write_json_atomic(run / "plans" / "1-12-graph.json",
                      fixture_plan(1, 12, "graph", "case1", o.poses, 0.8, false));
    write_json_atomic(run / "plans" / "2-9-straight.json",
                      fixture_plan(2, 9, "straight", nullptr, o.poses, 0.4, false));
    json planners = json::array();
    planners.push_back({{"method", "gd-energy"},
                        {"followable_rate", o.followable_rate},
                        {"spl", 0.75},
                        {"spl_shortcut", 0.5},
                        {"median_distinct_ratio", 0.8125},
                        {"median_max_step_m", 0.4375},
                        {"median_length_ratio", 1.1875},
                        {"ms_per_plan", 35.5},
                        {"followable", {true, false}},
                        {"distinct_ratio", {0.8, 0.825}},
                        {"max_step_m", {0.4, 0.475}},
                        {"length_ratio", {1.1, 1.275}}});
    planners.push_back({{"method", "graph"},
                        {"followable_rate", 0.65},
                        {"spl", 0.55},
                        {"spl_shortcut", 0.25},
                        {"success_shortcut", 0.5},
                        {"graph", {{"edges", 40}, {"shortcuts", 8}, {"shortcut_precision", 0.9}}},
                        {"median_distinct_ratio", 0.9375},
                        {"median_max_step_m", 0.3125},
                        {"median_length_ratio", 1.0625},
                        {"ms_per_plan", 4.25},
                        {"followable", {true, true}},
                        {"distinct_ratio", {0.9, 0.975}},
                        {"max_step_m", {0.3, 0.325}},
                        {"length_ratio", {1.0, 1.125}}});
    write_json_atomic(
        run / "benchmark.json",
        {{"pairs", 2}, {"seed", 5}, {"points", 5}, {"shortcut_pairs", 1}, {"planners", planners}});
    int index = 0;
    for (const auto& name : fixture_figures(o))
        write_png(run / "figures" / name,
                  fixture_image(40 + 4 * (index++ % 5), 30, o.figure_shade));
    return run;
}

// Checks that every element is closed in order (void elements excepted), skipping comments,
// the doctype and the contents of <style>. Returns "" when balanced, else what went wrong.
inline std::string html_balance_error(const std::string& page) {
    static const std::set<std::string> k_void = {"area",   "base",  "br",    "col",  "embed",
                                                 "hr",     "img",   "input", "link", "meta",
                                                 "source", "track", "wbr"};
    std::vector<std::string> stack;
    size_t i = 0;
    while ((i = page.find('<', i)) != std::string::npos) {
        if (page.compare(i, 4, "<!--") == 0) {
            i = page.find("-->", i);
            if (i == std::string::npos) return "unclosed comment";
            continue;
        }
        const size_t end = page.find('>', i);
        if (end == std::string::npos) return "unclosed tag at " + std::to_string(i);
        std::string tag = page.substr(i + 1, end - i - 1);
        i = end + 1;
        if (tag.empty() || tag[0] == '!') continue;
        const bool closing = tag[0] == '/';
        if (closing) tag = tag.substr(1);
        std::string name;
        for (char c : tag) {
            if (std::isalnum(static_cast<unsigned char>(c)))
                name += static_cast<char>(std::tolower(c));
            else
                break;
        }
        if (name.empty()) return "bad tag <" + tag + ">";
        if (closing) {
            if (stack.empty() || stack.back() != name)
                return "</" + name + "> closes <" +
                       (stack.empty() ? std::string("nothing") : stack.back()) + ">";
            stack.pop_back();
        } else if (!k_void.count(name) && tag.back() != '/') {
            stack.push_back(name);
            if (name == "style" || name == "script") {
                const size_t close = page.find("</" + name, i);
                if (close == std::string::npos) return "unclosed <" + name + ">";
                i = close;
            }
        }
    }
    if (!stack.empty()) return "<" + stack.back() + "> never closed";
    return "";
}

// The src attributes of every <img>.
inline std::vector<std::string> img_sources(const std::string& page) {
    std::vector<std::string> out;
    for (size_t i = page.find("<img "); i != std::string::npos; i = page.find("<img ", i + 1)) {
        const size_t end = page.find('>', i);
        const size_t src = page.find("src=\"", i);
        if (src == std::string::npos || src > end) {
            out.push_back("");
            continue;
        }
        out.push_back(page.substr(src + 5, page.find('"', src + 5) - src - 5));
    }
    return out;
}

}  // namespace lm::test
