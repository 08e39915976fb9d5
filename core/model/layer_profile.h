// Per-layer wall time of the models' forward and backward passes, for benchmarks (bench train)
// and the tests of which layers a pass runs: filled while set, keyed by the layers that
// Vae::layers() names.
#pragma once

#include <map>

namespace lm {

namespace nn {
class Layer;
}

struct LayerProfile {
    struct Entry {
        double forward = 0, backward = 0;
        long calls = 0;
    };
    std::map<const nn::Layer*, Entry> layers;
};
void set_layer_profile(LayerProfile* profile);  // null turns profiling off

}  // namespace lm
