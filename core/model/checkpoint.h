// model.lmv, the checkpoint file (little-endian):
//   magic "LMVAE\r\n\x1a" · u32 format version · u64 file length · u64 header length ·
//   header JSON {"architecture": VaeConfig, "optimizer": {...}|null, "training": {...}|null} ·
//   u32 tensor count · per tensor: u32 name length, name, u32 rank, i64 dims…, f32 values ·
//   u32 CRC-32 of every byte before it.
// Tensors: the model's parameters by name ("conv2d_1/weight", …) and optimiser slots
// ("optimizer/<slot>/<parameter>"). Version 2 adds, for a vae-gan run, the header's
// "discriminator" {"architecture", "parameters", "optimizer"} and its tensors
// "discriminator/<layer>/<param>" and "discriminator/optimizer/<slot>/<layer>/<param>";
// version 1 files (no discriminator) still load. Written atomically. Readers throw InputError
// naming the file: missing, truncated, corrupted (CRC), foreign (magic), newer version, wrong
// tensors.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/model/discriminator.h"
#include "core/model/vae.h"
#include "core/nn/optimizer.h"

namespace lm {

constexpr std::uint32_t k_checkpoint_version = 2;

// optimizer may be null (inference-only checkpoint); training is any JSON (null when none).
// discriminator (and its optimiser, which may be null) only for a vae-gan run.
void save_checkpoint(const std::filesystem::path& file, Vae& vae, const nn::Optimizer* optimizer,
                     const nlohmann::json& training, Discriminator* discriminator = nullptr,
                     const nn::Optimizer* discriminator_optimizer = nullptr);

struct Checkpoint {
    Vae vae;
    std::unique_ptr<nn::Optimizer> optimizer;                // null when the file holds none
    nlohmann::json training;                                 // null when the file holds none
    std::optional<Discriminator> discriminator;              // vae-gan runs only
    std::unique_ptr<nn::Optimizer> discriminator_optimizer;  // null when the file holds none
};
// optimizer_slots = false skips the optimiser's per-parameter state (inference needs only the
// weights); the optimizer object and its settings are still read, and every check still runs.
Checkpoint read_checkpoint(const std::filesystem::path& file, bool optimizer_slots = true);

}  // namespace lm
