#include "report/cli/nav_run.h"

#include <cstdio>
#include <optional>
#include <sstream>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/json_fields.h"
#include "core/data/dataset.h"
#include "core/data/run_folder.h"
#include "core/model/checkpoint.h"
#include "core/model/vae.h"
#include "core/nav/graph.h"

namespace lm::cli {

struct NavRun {
    Vae vae;
    std::optional<Discriminator> discriminator;  // a vae-gan run's
    std::unique_ptr<NavSession> session;
    std::filesystem::path data;  // the data set folder
    explicit NavRun(Checkpoint c)
        : vae(std::move(c.vae)), discriminator(std::move(c.discriminator)) {}
};

namespace {

// --similarity feature's space: the discriminator's Dis_l for a vae-gan run (the features its
// reconstruction term is measured in), else the encoder's pooled convolution. The frames'
// features are computed when a plan first asks and cached in RUN/features.bin, keyed by the
// space so a cache of the other one is never read.
void use_feature_space(const NavRun& run, const RunFolder& folder, NavData& data) {
    const ImageFeatures* space =
        run.discriminator ? static_cast<const ImageFeatures*>(&*run.discriminator) : &run.vae;
    data.features = space;
    data.feature_space = run.discriminator ? "discriminator" : "encoder";
    data.frame_features = [space, file = folder.features_cache(),
                           key = data.key + "|features|" +
                                 data.feature_space](const MatrixRf& frames) {
        if (auto cached = load_latents(file, key); cached && cached->rows() == frames.rows())
            return std::move(*cached);
        MatrixRf features = space->features(frames);
        save_latents(file, features, key);
        return features;
    };
}

}  // namespace

NavSession& session_of(NavRun& run) {
    return *run.session;
}

NovelViews load_novel_views(NavRun& run, int count) {
    const auto folder = run.data / "novel";
    const std::string render = " (render them with `latentmap house --out " + run.data.string() +
                               " --novel " + std::to_string(count) + "`)";
    if (!std::filesystem::is_directory(folder / "frames"))
        throw_input_error(folder.string(), "no novel views in the data set" + render);
    const Dataset novel = load_dataset(folder, run.vae.config().width);
    if (!novel.has_poses())
        throw_input_error((folder / "poses.csv").string(), "novel views need their poses");
    if (novel.count() < count)
        throw_input_error(folder.string(), "holds " + std::to_string(novel.count()) +
                                               " novel views, fewer than --novel " +
                                               std::to_string(count) + render);
    NovelViews out;
    out.images = novel.frames.topRows(count);
    out.poses.assign(novel.poses.begin(), novel.poses.begin() + count);
    MatrixRf logvar;
    run.vae.encode(out.images, out.latents, logvar);
    return out;
}

std::shared_ptr<NavRun> load_nav_run(const std::filesystem::path& run) {
    if (!std::filesystem::is_directory(run))
        throw_input_error(run.string(), "expected a run folder");
    const RunFolder folder{run};
    const auto model_file = folder.model_file();
    if (!std::filesystem::exists(model_file))
        throw_input_error(model_file.string(),
                          "no model in this run folder (train one with `latentmap train`)");
    const auto config_file = folder.config_file();
    const nlohmann::json config = read_json(config_file);
    check_run_format(config, config_file);
    const JsonFields fields(config, config_file.string());
    const std::string data_folder = fields.string("data", "the data set folder");
    auto loaded = std::make_shared<NavRun>(read_checkpoint(model_file, false));
    loaded->data = data_folder;
    const Vae& vae = loaded->vae;
    const Dataset dataset = load_dataset(data_folder, vae.config().width);
    if (dataset.frames.cols() != vae.output_dim())
        throw_input_error(data_folder, "frames do not match the model's image size");

    NavData data;
    data.decoder = &loaded->vae;
    data.width = dataset.width;
    data.height = dataset.height;
    data.channels = dataset.channels;
    data.frames = dataset.frames;
    data.key = sha256_file(model_file) + "|" + dataset.hash;
    const auto latents_file = folder.latents_cache();
    if (auto cached = load_latents(latents_file, data.key);
        cached && cached->rows() == dataset.frames.rows() && cached->cols() == vae.latent_dim()) {
        data.latents = std::move(*cached);
    } else {
        MatrixRf logvar;
        vae.encode(dataset.frames, data.latents, logvar);  // encode batches internally
        save_latents(latents_file, data.latents, data.key);
    }
    use_feature_space(*loaded, folder, data);
    data.poses = dataset.poses;
    data.cache_folder = run;
    // A model trained with the time-contrastive term: its margin says what the latent calls near.
    if (config.contains("temporal") && config["temporal"].is_object())
        data.temporal_margin = fields.object("temporal").number("margin");
    loaded->session = std::make_unique<NavSession>(std::move(data));
    return loaded;
}

void check_planner_bounds(int points, int sweeps, int k, int samples, int window) {
    if (points < 2 || points > 10000)
        throw_input_error("--points", "expected 2..10000 points, got " + std::to_string(points));
    if (sweeps < 0 || sweeps > 100000)
        throw_input_error("--sweeps", "expected an integer in 0..100000");
    if (k < 1 || k > 1000) throw_input_error("--k", "expected an integer in 1..1000");
    if (samples < 0 || samples > 1000)
        throw_input_error("--samples", "expected an integer in 0..1000");
    if (window < 0 || window > 1000)
        throw_input_error("--window", "expected tour steps in 0..1000");
}

std::vector<int> parse_frame_list(const std::string& option, const std::string& text, int count) {
    std::vector<int> rows;
    std::stringstream stream(text);
    std::string token;
    while (std::getline(stream, token, ',')) {
        if (token.empty()) continue;
        size_t used = 0;
        long long frame = 0;
        try {
            frame = std::stoll(token, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != token.size())
            throw_input_error(option,
                              "expected frame numbers separated by commas, got '" + token + "'");
        rows.push_back(frame_row(option, frame, count));
    }
    if (rows.empty()) throw_input_error(option, "expected at least one frame number");
    return rows;
}

std::vector<std::string> parse_name_list(const std::string& text) {
    std::vector<std::string> names;
    std::stringstream stream(text);
    std::string token;
    while (std::getline(stream, token, ','))
        if (!token.empty()) names.push_back(token);
    return names;
}

std::string number_or_dash(const nlohmann::json& value, const char* format, double scale) {
    if (!value.is_number()) return "-";
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), format, scale * value.get<double>());
    return buffer;
}

}  // namespace lm::cli
