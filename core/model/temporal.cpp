#include "core/model/temporal.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/common/error.h"
#include "core/common/json_fields.h"

namespace lm {

void validate(const TemporalOptions& o) {
    if (!(std::isfinite(o.weight) && o.weight >= 0 && o.weight <= 1e6))
        throw_input_error("--temporal", "expected a weight in 0..1e6 (0: the thesis's loss)");
    if (o.window < 1 || o.window > 10000)
        throw_input_error("--temporal-window", "expected tour steps in 1..10000");
    if (o.far <= o.window || o.far > 1000000)
        throw_input_error("--temporal-far", "expected more tour steps than --temporal-window (" +
                                                std::to_string(o.window) + ")");
    if (!(std::isfinite(o.margin) && o.margin > 0 && o.margin <= 1000))
        throw_input_error("--temporal-margin", "expected a latent distance in (0, 1000]");
}

nlohmann::json to_json(const TemporalOptions& o) {
    return {{"weight", o.weight}, {"window", o.window}, {"far", o.far}, {"margin", o.margin}};
}

TemporalOptions temporal_from_json(const nlohmann::json& j, const std::string& where) {
    TemporalOptions o;
    if (!j.is_object()) return o;
    const JsonFields f(j, where);
    o.weight = f.number_or("weight", o.weight);
    o.window = f.integer_or("window", o.window);
    o.far = f.integer_or("far", o.far);
    o.margin = f.number_or("margin", o.margin);
    return o;
}

double temporal_term(const float* mu, const int* frames, int n, int k, const TemporalOptions& o,
                     float* dmu) {
    LM_CHECK(o.enabled() && n >= 1 && k >= 1, "temporal_term: bad arguments");
    // First count the pairs of each kind, so each mean's gradient is scaled once.
    int near = 0, far = 0;
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
            const int gap = std::abs(frames[a] - frames[b]);
            near += gap <= o.window;
            far += gap > o.far;
        }
    double near_sum = 0, far_sum = 0;
    const double near_scale = near ? o.weight / near : 0, far_scale = far ? o.weight / far : 0;
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
            const int gap = std::abs(frames[a] - frames[b]);
            const bool is_near = gap <= o.window, is_far = gap > o.far;
            if (!is_near && !is_far) continue;
            const float* ma = mu + std::size_t(a) * k;
            const float* mb = mu + std::size_t(b) * k;
            double d2 = 0;
            for (int j = 0; j < k; ++j) d2 += double(ma[j] - mb[j]) * double(ma[j] - mb[j]);
            // ∂/∂μa of c·‖Δ‖² is 2c Δ; of c·(m − ‖Δ‖)² it is −2c (m − ‖Δ‖) Δ / ‖Δ‖ (Δ = μa − μb).
            double factor = 0;
            if (is_near) {
                near_sum += d2;
                factor = 2 * near_scale;
            } else {
                const double d = std::sqrt(d2), hinge = o.margin - d;
                if (hinge <= 0) continue;
                far_sum += hinge * hinge;
                factor =
                    d > 1e-12 ? -2 * far_scale * hinge / d : 0;  // coincident means: no direction
            }
            float* ga = dmu + std::size_t(a) * k;
            float* gb = dmu + std::size_t(b) * k;
            for (int j = 0; j < k; ++j) {
                const float g = float(factor * (double(ma[j]) - double(mb[j])));
                ga[j] += g;
                gb[j] -= g;
            }
        }
    return n * (near_scale * near_sum + far_scale * far_sum);
}

std::vector<int> temporal_epoch_order(const std::vector<int>& order, int count,
                                      const TemporalOptions& o, nn::Rng& rng) {
    LM_CHECK(o.enabled() && count >= 2 && int(order.size()) == count,
             "temporal_epoch_order: bad arguments");
    std::vector<int> out;
    out.reserve(order.size());
    for (std::size_t i = 0; out.size() < order.size(); ++i) {
        const int anchor = order[i];
        out.push_back(anchor);
        if (out.size() == order.size()) break;
        const int step = 1 + int(rng.below(std::uint64_t(o.window)));
        int partner = rng.below(2) ? anchor + step : anchor - step;
        if (partner < 0 || partner >= count) partner = 2 * anchor - partner;  // reflect at the ends
        out.push_back(std::clamp(partner, 0, count - 1));
    }
    return out;
}

}  // namespace lm
