#include "report/figures_run.h"

#include <algorithm>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/data/floorplan.h"
#include "core/data/poses.h"
#include "core/nav/planner.h"
#include "core/nav/session.h"
#include "render/gl/png.h"
#include "report/html.h"
#include "report/run_folder.h"

namespace lm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ablation.json's houses as figure panels: each row's label, success and SPLs.
std::vector<AblationPanel> ablation_panels(const json& ablation) {
    std::vector<AblationPanel> panels;
    for (const auto& house : ablation["houses"]) {
        AblationPanel panel;
        panel.house = house["house"].get<std::string>();
        for (const auto& row : house["rows"]) {
            BenchmarkRow r;
            r.method = row.value("row", std::string("?"));
            r.has_followable = row.contains("success") && row["success"].is_number();
            if (r.has_followable) r.followable_rate = row["success"].get<double>();
            if (row.contains("spl") && row["spl"].is_number()) r.spl = row["spl"].get<double>();
            if (row.contains("spl_shortcut") && row["spl_shortcut"].is_number())
                r.spl_shortcut = row["spl_shortcut"].get<double>();
            panel.rows.push_back(r);
        }
        panels.push_back(panel);
    }
    return panels;
}

[[noreturn]] void bad_field(const std::string& file, const std::string& field,
                            const std::string& what) {
    throw_input_error(file, "field '" + field + "': expected " + what);
}

const json* find_path(const json& j, const std::string& dotted) {
    const json* at = &j;
    std::stringstream ss(dotted);
    std::string part;
    while (std::getline(ss, part, '.')) {
        if (!at->is_object() || !at->contains(part)) return nullptr;
        at = &(*at)[part];
    }
    return at;
}

std::vector<double> numbers(const json& plan, const std::string& field, const std::string& file) {
    const json* v = find_path(plan, field);
    if (!v || v->is_null()) return {};
    if (!v->is_array()) bad_field(file, field, "an array of numbers");
    std::vector<double> out;
    for (const auto& x : *v) {
        if (!x.is_number()) bad_field(file, field, "an array of numbers");
        out.push_back(x.get<double>());
    }
    return out;
}

std::vector<int> frames_of(const json& plan, const std::string& field, const std::string& file,
                           bool required) {
    const json* v = find_path(plan, field);
    if (!v || v->is_null()) {
        if (required) bad_field(file, field, "an array of 1-based frame numbers");
        return {};
    }
    if (!v->is_array()) bad_field(file, field, "an array of 1-based frame numbers");
    std::vector<int> out;
    for (const auto& x : *v) {
        if (!x.is_number_integer() || x.get<long long>() < 1)
            bad_field(file, field, "an array of 1-based frame numbers");
        out.push_back(x.get<int>());
    }
    return out;
}

MatrixRf points_of(const json& plan, const std::string& field, const std::string& file,
                   bool required) {
    const json* v = find_path(plan, field);
    if (!v || v->is_null()) {
        if (required) bad_field(file, field, "an array of latent points");
        return {};
    }
    if (!v->is_array()) bad_field(file, field, "an array of latent points");
    if (v->empty()) return {};
    const std::size_t k = (*v)[0].is_array() ? (*v)[0].size() : 0;
    if (k == 0) bad_field(file, field, "an array of latent points (arrays of numbers)");
    MatrixRf out(v->size(), k);
    for (std::size_t i = 0; i < v->size(); ++i) {
        const json& row = (*v)[i];
        if (!row.is_array() || row.size() != k)
            bad_field(file, field, "latent points of one length " + std::to_string(k));
        for (std::size_t j = 0; j < k; ++j) {
            if (!row[j].is_number()) bad_field(file, field, "numbers");
            out(i, j) = row[j].get<float>();
        }
    }
    return out;
}

bool nonempty_array(const json& value) {
    return value.is_array() && !value.empty();
}

// Every entry a frame number within 1..count, as `figures` draws a route (and at least one).
bool frames_in_range(const json& frames, std::size_t count) {
    if (!nonempty_array(frames)) return false;
    for (const auto& f : frames)
        if (!f.is_number_integer() || f.get<long long>() < 1 ||
            f.get<long long>() > static_cast<long long>(count))
            return false;
    return true;
}

// Latent points (arrays) of size k, at least one, as `figures` decodes them.
bool points_of_size(const json& points, int k) {
    return nonempty_array(points) && points[0].is_array() && int(points[0].size()) == k;
}

}  // namespace

PlanFigureData plan_figure_data(const PlanFile& plan_file) {
    const json& plan = plan_file.json;
    const std::string file = plan_file.file.string();
    PlanFigureData p;
    p.name = plan_file.key;
    p.method = plan_file.method;
    p.label = plan_file.label;
    p.path = points_of(plan, "path", file, true);
    p.route = frames_of(plan, "route", file, true);
    p.ideal_route = frames_of(plan, "ideal_route", file, false);
    p.ideal_path = points_of(plan, "ideal_path", file, false);
    p.distdiff_image = numbers(plan, "distdiff.image", file);
    p.distdiff_latent = numbers(plan, "distdiff.latent", file);
    p.route_image = numbers(plan, "neighbours.route_image", file);
    p.ideal_image = numbers(plan, "neighbours.ideal_image", file);
    p.route_latent = numbers(plan, "neighbours.route_latent", file);
    p.ideal_latent = numbers(plan, "neighbours.ideal_latent", file);
    p.history_length = numbers(plan, "history.length", file);
    p.history_energy = numbers(plan, "history.energy", file);
    if (p.path.rows() > 0 && p.ideal_path.rows() > 0 && p.path.cols() != p.ideal_path.cols())
        bad_field(file, "ideal_path", "points of the same size as 'path'");
    return p;
}

namespace {

// The model's shape, decoder and layer list when the run has a model; else the shape alone
// from config.json's "model", when it says.
void read_model(const RunFolder& run, FiguresRun& out) {
    RunFigureInputs& in = out.inputs;
    if (run.has_model) {
        out.vae.emplace(load_vae(run.model_file()));
        const VaeConfig& c = out.vae->config();
        in.shape = {c.width, c.height, c.channels};
        in.decoder = &*out.vae;
        in.layers = out.vae->describe();
        in.input_shape = {c.channels, c.height, c.width};
    } else if (run.config.contains("model") && run.config["model"].is_object()) {
        const VaeConfig c =
            vae_config_from_json(run.config["model"], run.config_file().string() + ": model");
        in.shape = {c.width, c.height, c.channels};
    }
}

// Frames at the model's size, read as PNG (what `house` and `frames` write), into out.frames;
// the first file that is not such a PNG leaves them unread, with a note saying why.
void read_frames(const RunFolder& run, FiguresRun& out) {
    RunFigureInputs& in = out.inputs;
    MatrixRf frames(run.frame_files.size(), in.shape.size());
    for (std::size_t i = 0; i < run.frame_files.size(); ++i) {
        const fs::path file = run.frame_files[i];
        if (file.extension() != ".png" && file.extension() != ".PNG") {
            out.notes.push_back(file.string() + ": not a PNG; real-frame figures skipped");
            return;
        }
        const Image8 im = read_png(file).image;
        if (im.width != in.shape.width || im.height != in.shape.height) {
            out.notes.push_back(file.string() + ": " + std::to_string(im.width) + "x" +
                                std::to_string(im.height) + ", the model expects " +
                                std::to_string(in.shape.width) + "x" +
                                std::to_string(in.shape.height) + "; real-frame figures skipped");
            return;
        }
        const int plane = im.width * im.height;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                for (int c = 0; c < in.shape.channels; ++c) {
                    const int source = im.channels >= 3 ? std::min(c, 2) : 0;
                    frames(i, c * plane + y * im.width + x) = im.at(x, y, source) / 255.f;
                }
    }
    out.frames = std::move(frames);
    in.frames = &out.frames;
}

// benchmark.json's planner rows. throws InputError naming the file and the field.
std::vector<BenchmarkRow> benchmark_rows(const json& b, const std::string& file) {
    if (!b.contains("planners") || !b["planners"].is_array())
        throw_input_error(file, "field 'planners': expected an array");
    std::vector<BenchmarkRow> rows;
    for (const auto& p : b["planners"]) {
        BenchmarkRow r;
        if (!p.contains("method") || !p["method"].is_string())
            throw_input_error(file, "field 'planners[].method': expected a name");
        r.method = benchmark_entry_name(b, p);
        auto number = [&](const char* field, double& v) {
            if (!p.contains(field) || p[field].is_null()) return false;
            if (!p[field].is_number())
                throw_input_error(
                    file, std::string("field 'planners[].") + field + "': expected a number");
            v = p[field].get<double>();
            return true;
        };
        r.has_followable = number("followable_rate", r.followable_rate);
        number("median_distinct_ratio", r.median_distinct_ratio);
        number("ms_per_plan", r.ms_per_plan);
        double value = 0;
        if (number("spl", value)) r.spl = value;
        if (number("spl_shortcut", value)) r.spl_shortcut = value;
        rows.push_back(r);
    }
    return rows;
}

}  // namespace

std::unique_ptr<FiguresRun> load_figures_run(const fs::path& dir) {
    const RunFolder run = read_run_folder(dir);
    auto out = std::make_unique<FiguresRun>();
    RunFigureInputs& in = out->inputs;
    in.run_name = run.name;
    for (const auto& h : run.history)
        in.history.push_back(
            {h.epoch, h.loss, h.reconstruction, h.kl, h.seconds, h.temporal, h.discriminator});
    if (run.config.contains("seed") && run.config["seed"].is_number_unsigned())
        in.seed = run.config["seed"].get<std::uint64_t>();
    read_model(run, *out);
    in.latent_mu = run.latent_mu;

    if (run.data_found) {
        if (!run.frame_files.empty()) read_frames(run, *out);
        if (run.has_poses) in.poses = read_poses_csv(run.data_dir / "poses.csv");
        if (run.has_floorplan) in.floorplan = read_floorplan(run.data_dir / "floorplan.json");
    } else if (run.has_config) {
        out->notes.push_back(
            "data set folder named by config.json not found; real-frame figures skipped");
    }

    for (const auto& plan : run.plans) in.plans.push_back(plan_figure_data(plan));
    if (run.benchmark) in.benchmark = benchmark_rows(*run.benchmark, run.benchmark_file().string());
    if (run.ablation) in.ablation = ablation_panels(*run.ablation);
    return out;
}

bool frames_usable(const RunFolder& run) {
    if (!run.data_found || run.frame_files.empty()) return false;
    const json& model = json_field(run.config, "model");
    const json& width_field = json_field(model, "width");
    const json& height_field = json_field(model, "height");
    const int width = width_field.is_number_integer() ? width_field.get<int>() : 0;
    const int height = height_field.is_number_integer() ? height_field.get<int>() : 0;
    for (const auto& file : run.frame_files) {
        const auto size = html::png_size(file);
        if (!size) return false;
        if (width > 0 && height > 0 && (size->width != width || size->height != height))
            return false;
    }
    return true;
}

FigureAvailability figure_availability(const RunFolder& run) {
    FigureAvailability a;
    const bool frames = frames_usable(run);
    const std::size_t frame_count = frames ? run.frame_files.size() : 0;
    const int k = run.has_model ? run.latent_size() : 0;
    a.model_reason = "no model (model.lmv)";
    a.latent_dim = k;
    const auto bit = [](bool present, unsigned input) { return present ? input : 0u; };
    const Eigen::Index latent_rows = run.latent_mu.rows();
    a.inputs =
        bit(!run.history.empty(), k_input_history) | bit(run.has_model, k_input_model) |
        bit(frames, k_input_frames) |
        bit(latent_rows > 0 && (!frames || std::size_t(latent_rows) == frame_count) &&
                run.latent_mu.cols() == k,
            k_input_frame_latents) |
        bit(run.has_model, k_input_layers) | bit(run.has_floorplan || run.has_poses, k_input_map) |
        bit(run.has_poses, k_input_poses) | bit(latent_rows > 0, k_input_latent) |
        bit(run.benchmark && nonempty_array(json_field(*run.benchmark, "planners")),
            k_input_benchmark) |
        bit(run.ablation && nonempty_array(json_field(*run.ablation, "houses")), k_input_ablation);
    for (const auto& key : run.plan_keys()) {
        std::vector<const PlanFile*> plans = run.plans_for(key);
        std::stable_sort(plans.begin(), plans.end(), [](const PlanFile* x, const PlanFile* y) {
            return figure_preference(x->method) < figure_preference(y->method);
        });
        CaseInputs inputs;
        inputs.name = key;
        for (const PlanFile* plan : plans) {
            inputs.methods.push_back(plan->label);
            inputs.plan_inputs.push_back(
                bit(frames && frames_in_range(json_field(plan->json, "route"), frame_count),
                    k_input_route_frames));
            const json& history = json_field(plan->json, "history");
            inputs.inputs |= bit(nonempty_array(json_field(history, "length")) ||
                                     nonempty_array(json_field(history, "energy")),
                                 k_input_descent_history);
        }
        const json& lead = plans.front()->json;
        const json& distdiff = json_field(lead, "distdiff");
        const json& neighbours = json_field(lead, "neighbours");
        inputs.inputs |=
            bit(frames && frames_in_range(json_field(lead, "ideal_route"), frame_count),
                k_input_ideal_frames) |
            bit(points_of_size(json_field(lead, "ideal_path"), k), k_input_ideal_path) |
            bit(nonempty_array(json_field(distdiff, "image")) ||
                    nonempty_array(json_field(distdiff, "latent")),
                k_input_distdiff) |
            bit(nonempty_array(json_field(neighbours, "route_image")), k_input_neighbours_image) |
            bit(nonempty_array(json_field(neighbours, "route_latent")), k_input_neighbours_latent);
        a.cases.push_back(inputs);
    }
    return a;
}

}  // namespace lm
