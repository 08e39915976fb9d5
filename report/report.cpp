#include "report/report.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/version.h"
#include "core/nav/evaluate.h"
#include "core/nav/planner.h"
#include "core/nav/session.h"
#include "render/figures/catalogue.h"
#include "render/scene/tour.h"
#include "report/figures_run.h"
#include "report/html.h"
#include "report/run_folder.h"

namespace lm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const json& k_null = json_null();

const json& field(const json& object, const std::string& key) {
    return json_field(object, key);
}

bool nonempty_array(const json& value) {
    return value.is_array() && !value.empty();
}

std::string fig_number(int chapter_6_index) {
    return "Fig 6." + std::to_string(chapter_6_index);
}

// Thesis figure for a per-case figure: offset 0 route, 1 ideal, 2 reconstructed, 3 distdiff,
// 4 neighbours-image, 5 neighbours-latent (Figs 6.2–6.7, 6.8–6.13, 6.14–6.19).
std::string case_thesis(const std::string& key, int offset) {
    const int index = case_index(key);
    if (index > 0) return fig_number(2 + 6 * (index - 1) + offset);
    return "like " + fig_number(2 + offset) + ", " + fig_number(8 + offset) + ", " +
           fig_number(14 + offset) + " (another start/goal pair)";
}

std::string pair_title(const std::string& key, const PlanFile& plan) {
    const std::string frames =
        "frame " + std::to_string(plan.from) + " → " + std::to_string(plan.to);
    const std::string title = case_title(key);
    return title.empty() ? "Route " + frames : title + ": " + frames;
}

void flatten(const json& value, const std::string& prefix,
             std::vector<std::pair<std::string, json>>& out) {
    if (value.is_object() && !value.empty()) {
        for (auto it = value.begin(); it != value.end(); ++it)
            flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else {
        out.emplace_back(prefix, value);
    }
}

// The catalogue's caption of figure `id` (render/figures/catalogue.h), each {name} marker
// replaced by its value (HTML, already escaped).
std::string catalogue_caption(std::string_view id,
                              const std::vector<std::pair<std::string, std::string>>& values = {}) {
    std::string text = catalogue_figure(id).caption;
    for (const auto& [name, value] : values) {
        const std::string marker = "{" + name + "}";
        const auto at = text.find(marker);
        if (at != std::string::npos) text.replace(at, marker.size(), value);
    }
    return text;
}

class ReportBuilder {
  public:
    ReportBuilder(const RunFolder& run)
        : run_(run), planned_(plan_figures(figure_availability(run))) {}

    // A figure of the catalogue: shown when RUN/figures has it; missing when `figures` would
    // have written it (the catalogue's decision for this run), so the report refuses.
    std::string figure(const std::string& file, const std::string& what, const std::string& thesis,
                       const std::string& css = "") {
        if (!run_.has_figure(file)) {
            if (planned_written(planned_, file)) missing_.push_back(file);
            return "";
        }
        if (std::find(used_.begin(), used_.end(), file) == used_.end()) used_.push_back(file);
        std::string caption = "<b>" + html::escape(file) + "</b> — " + what;
        caption += thesis.empty() ? " <i>No thesis counterpart.</i>"
                                  : " <i>Thesis: " + html::escape(thesis) + ".</i>";
        // The vector drawing of the same figure (figures --format svg|both), linked beside it.
        const std::string svg = fs::path(file).replace_extension(".svg").string();
        if (fs::is_regular_file(run_.figure_path(svg))) {
            if (std::find(svgs_.begin(), svgs_.end(), svg) == svgs_.end()) svgs_.push_back(svg);
            caption += " <a class=\"svg-link\" href=\"img/" + html::escape(svg) + "\">SVG</a>";
        }
        return html::figure("img/" + file, file, caption, html::png_size(run_.figure_path(file)),
                            css);
    }

    void note(const std::string& text) { notes_.push_back(text); }
    std::string note_html(const std::string& text) {
        note(text);
        return "<p class=\"note\">" + html::escape(text) + "</p>\n";
    }

    const std::vector<std::string>& missing() const { return missing_; }
    const std::vector<std::string>& used() const { return used_; }
    const std::vector<std::string>& svgs() const { return svgs_; }  // SVG files beside used figures
    const std::vector<std::string>& notes() const { return notes_; }
    std::vector<std::pair<fs::path, std::string>>& frame_copies() { return frame_copies_; }

  private:
    const RunFolder& run_;
    const std::vector<PlannedFigure> planned_;  // what `figures` writes for this run
    std::vector<std::string> missing_, used_, svgs_, notes_;
    std::vector<std::pair<fs::path, std::string>> frame_copies_;  // source, name under img/frames/
};

// Frames shown in the data set section: evenly spaced over the tour plus the plans' ends.
std::vector<int> sample_frames(const RunFolder& run) {
    const int count = static_cast<int>(run.frame_files.size());
    std::set<int> frames;
    if (count == 0) return {};
    const int even = std::min(count, 8);
    for (int i = 0; i < even; ++i)
        frames.insert(1 + static_cast<int>((long long)i * (count - 1) / std::max(1, even - 1)));
    for (const auto& plan : run.plans) {
        if (frames.size() >= 16) break;
        if (plan.from >= 1 && plan.from <= count) frames.insert(plan.from);
        if (plan.to >= 1 && plan.to <= count) frames.insert(plan.to);
    }
    return {frames.begin(), frames.end()};
}

std::string headline_item(const std::string& label, const std::string& value) {
    return "<div><span class=\"label\">" + html::escape(label) + "</span><span class=\"value\">" +
           html::escape(value) + "</span></div>";
}

// The data set's counts: folder, frames, model input, poses, floor plan, data hash.
std::string data_counts_table(const RunFolder& run) {
    const json& model = field(run.config, "model");
    std::vector<std::vector<html::Cell>> rows;
    rows.push_back({html::text_cell("folder"),
                    html::text_cell(run.data_dir.empty() ? "—" : run.data_dir.string())});
    rows.push_back({html::text_cell("frames"), run.data_found
                                                   ? html::num_cell(double(run.frame_files.size()))
                                                   : html::text_cell("—")});
    if (model.is_object())
        rows.push_back({html::text_cell("model input"),
                        html::text_cell(html::value_text(field(model, "width")) + " × " +
                                        html::value_text(field(model, "height")) + " × " +
                                        html::value_text(field(model, "channels")))});
    rows.push_back(
        {html::text_cell("poses"), html::text_cell(run.has_poses ? "yes (poses.csv)" : "no")});
    int rooms = -1;
    if (run.has_floorplan) {
        const json plan = read_json(run.data_dir / "floorplan.json");
        if (plan.contains("rooms") && plan["rooms"].is_array())
            rooms = static_cast<int>(plan["rooms"].size());
    }
    rows.push_back({html::text_cell("floor plan"),
                    html::text_cell(run.has_floorplan
                                        ? "yes (" + std::to_string(std::max(rooms, 0)) + " rooms)"
                                        : "no")});
    rows.push_back(
        {html::text_cell("data hash (SHA-256)"),
         html::raw_cell("<code>" + html::escape(html::value_text(field(run.config, "data_hash"))) +
                        "</code>")});
    return html::table({"", "value"}, rows, "Counts", false);
}

// dataset.json flattened into a table, or a note that there is none.
std::string provenance_part(const RunFolder& run, ReportBuilder& b) {
    if (run.provenance.empty())
        return b.note_html("The data set has no dataset.json: provenance unknown.");
    std::vector<std::pair<std::string, json>> items;
    flatten(run.provenance, "", items);
    std::vector<std::vector<html::Cell>> prov;
    for (const auto& [key, value] : items)
        prov.push_back({html::Cell{key, false, false, "key"}, html::json_cell(value)});
    return "<h3>Provenance</h3>\n" + html::table({"dataset.json", "value"}, prov, "", false);
}

// The sample frames (sample_frames), each queued for copying under img/frames/.
std::string sample_frames_part(const RunFolder& run, ReportBuilder& b) {
    const auto frames = sample_frames(run);
    if (frames.empty()) return "";
    std::string out = "<h3>Sample frames</h3>\n<div class=\"frames\">\n";
    for (int frame : frames) {
        const fs::path& source = run.frame_files[frame - 1];
        const std::string name = "frames/" + source.filename().string();
        b.frame_copies().emplace_back(source, name);
        std::optional<html::PixelSize> size;
        if (source.extension() == ".png") size = html::png_size(source);
        out += html::figure("img/" + name, "frame " + std::to_string(frame),
                            "frame " + std::to_string(frame), size);
    }
    out +=
        "</div>\n<p class=\"note\">Evenly spaced over the tour, plus the start and goal "
        "frames of the plans.</p>\n";
    return out;
}

// The floor plan figure, or the tour from above standing in for it, or a note that neither is
// there.
std::string floorplan_part(const RunFolder& run, ReportBuilder& b) {
    std::string out;
    const CatalogueFigure& floorplan = catalogue_figure("floorplan");
    std::string figs = b.figure(
        "floorplan.png",
        run.has_floorplan ? catalogue_caption("floorplan")
                          : "No floorplan.json: the camera tour seen from above (poses.csv), "
                            "coloured by frame number, stands in for the floor plan.",
        run.has_floorplan ? floorplan.thesis : "");
    if (!figs.empty()) out += "<div class=\"figures\">\n" + figs + "</div>\n";
    if (!run.has_floorplan && !run.has_poses && run.data_found)
        out +=
            b.note_html("The data set has no floorplan.json and no poses: no floor plan figure.");
    return out;
}

std::string data_section(const RunFolder& run, ReportBuilder& b) {
    std::string out = "<section id=\"data\">\n<h2>1. The data set</h2>\n";
    out +=
        "<p>The camera tour the map is learned from (thesis §4.1): frames in tour order, numbered "
        "from 1.</p>\n";
    out += data_counts_table(run);
    if (!run.data_found) {
        out += b.note_html(
            run.data_dir.empty()
                ? "config.json names no data set: no sample frames, counts or provenance."
                : "The data set folder " + run.data_dir.string() +
                      " was not found: no sample frames or provenance.");
    } else {
        out += provenance_part(run, b);
        out += sample_frames_part(run, b);
    }
    out += floorplan_part(run, b);
    out += "</section>\n";
    return out;
}

// What the history's reconstruction column sums for the run's loss (config.json).
std::string reconstruction_label(const json& config) {
    if (field(config, "loss") != json("vae-gan")) return "final reconstruction (BCE)";
    std::string terms = "discriminator features";
    const json& options = field(config, "vaegan");
    for (const auto& [key, name] : {std::pair{"pixel", "pixel BCE"},
                                    {"edges", "edge difference"},
                                    {"ssim", "structural dissimilarity"}})
        if (const json& w = field(options, key); w.is_number() && w.get<double>() > 0)
            terms += " + " + html::value_text(w) + " × " + name;
    return "final reconstruction (" + terms + ")";
}

std::string training_section(const RunFolder& run, ReportBuilder& b) {
    std::string out = "<section id=\"training\">\n<h2>2. Training</h2>\n";
    out +=
        "<p>The VAE minimises the negative evidence lower bound (ELBO) per image: binary "
        "cross-entropy over every pixel "
        "and channel plus the KL divergence of the approximate posterior from the prior (thesis "
        "§3.3, §4.2).</p>\n";
    if (!run.has_history || run.history.empty()) {
        out +=
            b.note_html("No history.csv (or it has no epochs): no loss curve or training numbers.");
        out += "</section>\n";
        return out;
    }
    const HistoryRow& last = run.history.back();
    const auto best =
        std::min_element(run.history.begin(), run.history.end(),
                         [](const HistoryRow& a, const HistoryRow& c) { return a.loss < c.loss; });
    const bool vaegan = field(run.config, "loss") == json("vae-gan");
    if (vaegan)
        out +=
            "<p>This run was trained with <code>--loss vae-gan</code> (Larsen et al. 2016): the "
            "reconstruction term is measured in a discriminator's intermediate features instead "
            "of pixels, the decoder also learns to fool the discriminator, and the "
            "discriminator's own loss is drawn as its own part of the loss figure.</p>\n";
    std::vector<std::vector<html::Cell>> rows = {
        {html::text_cell("epochs"), html::num_cell(last.epoch)},
        {html::text_cell("final loss (−ELBO, nats/image)"), html::num_cell(last.loss)},
        {html::text_cell(reconstruction_label(run.config)), html::num_cell(last.reconstruction)},
        {html::text_cell("final KL"), html::num_cell(last.kl)},
        {html::text_cell("best loss (epoch " + std::to_string(best->epoch) + ")"),
         html::num_cell(best->loss)},
        {html::text_cell("training time (s)"), html::num_cell(run.training_seconds())},
    };
    if (last.discriminator)
        rows.push_back(
            {html::text_cell("final discriminator loss"), html::num_cell(*last.discriminator)});
    for (const char* key : {"optimizer", "lr", "batch"}) {
        const json& v = field(run.config, key);
        if (!v.is_null()) rows.push_back({html::text_cell(key), html::json_cell(v)});
    }
    if (vaegan) {
        const json& gamma = field(field(run.config, "vaegan"), "gamma");
        if (!gamma.is_null())
            rows.push_back({html::text_cell("γ (vae-gan)"), html::json_cell(gamma)});
    }
    out += html::table({"", "value"}, rows, "Final ELBO parts (last row of history.csv)");
    if (run.sharpness) {
        const json& s = *run.sharpness;
        std::vector<std::vector<html::Cell>> sharp = {
            {html::text_cell("image-gradient magnitude, reconstructions / frames"),
             html::json_cell(field(s, "gradient_ratio"))},
            {html::text_cell("SSIM of reconstructions against the frames"),
             html::json_cell(field(s, "ssim"))},
            {html::text_cell("frames measured"), html::json_cell(field(s, "count"))},
        };
        out += html::table({"", "value"}, sharp,
                           "Sharpness of reconstructions (sharpness.json: the same frames, spread "
                           "evenly over the tour, for every run of a data set; 1 = as sharp as "
                           "the frames)");
    }
    out += "<p class=\"note\">Training time is " +
           std::string(run.history_cumulative
                           ? "the last value of the seconds column (it reads as a clock)"
                           : "the sum of the per-epoch seconds column") +
           "; times are wall-clock on a shared machine.</p>\n";
    const bool two_d = run.latent_size() == 2;
    out += "<div class=\"figures wide\">\n" +
           b.figure("loss.png", catalogue_caption("loss"),
                    two_d ? "Fig B.1 (2-D latent model)" : catalogue_figure("loss").thesis) +
           "</div>\n</section>\n";
    return out;
}

std::string map_section(const RunFolder& run, ReportBuilder& b) {
    std::string out = "<section id=\"map\">\n<h2>3. The map</h2>\n";
    out +=
        "<p>The learned latent space (thesis §4.3): slices decoded on a grid, samples from the "
        "prior, "
        "reconstructions, the encoded tour, and the network itself.</p>\n";
    const int k = run.latent_size();
    std::string figs;
    int grids = 0;
    for (const auto& file : run.figures) {
        if (file.rfind("grid-d", 0) != 0) continue;
        const std::string dims = file.substr(6, file.size() - 6 - 4);
        std::string dims_text = html::escape(dims);
        std::string thesis = catalogue_figure("grid").thesis;
        if (dims.size() == 2) {
            const int a = dims[0] - '0', c = dims[1] - '0';
            dims_text = std::to_string(a) + " and " + std::to_string(c);
            if (k == 2)
                thesis = "Fig B.2 (2-D latent model)";
            else if (a == k - 1 && c == k)
                thesis = "Fig 4.2 (the last two dimensions)";
            else if (a == 1 && c == 2)
                thesis = "Fig C.2 (the first two dimensions)";
        }
        figs += b.figure(file, catalogue_caption("grid", {{"dims", dims_text}}), thesis);
        ++grids;
    }
    // Without any grid, the one over the last two dimensions stands for all (when it is due).
    if (grids == 0)
        b.figure("grid-d" +
                     (k >= 2 ? std::to_string(k - 1) + std::to_string(k) : std::string("12")) +
                     ".png",
                 "", "");
    for (const char* id : {"samples", "reconstructions", "latent-map", "architecture"})
        figs +=
            b.figure(std::string(id) + ".png", catalogue_caption(id), catalogue_figure(id).thesis);
    if (!figs.empty()) out += "<div class=\"figures\">\n" + figs + "</div>\n";
    if (!run.has_model)
        out += b.note_html(
            "No model.lmv in the run: no grid slices, samples, reconstructions or architecture.");
    if (!run.has_latent) out += b.note_html("No latent.csv in the run: no latent map.");
    out += "</section>\n";
    return out;
}

html::Cell followable_cell(const json& value) {
    html::Cell cell = html::json_cell(value);
    if (value.is_boolean()) cell.css_class = value.get<bool>() ? "yes" : "no";
    return cell;
}

// Every planner's metrics of one start/goal pair (RUN/plans/*.json).
std::string plan_metrics_table(const std::vector<const PlanFile*>& plans) {
    std::vector<std::vector<html::Cell>> rows;
    for (const PlanFile* plan : plans) {
        const json& m = field(plan->json, "metrics");
        const json& rooms = field(m, "rooms");
        std::string room_text =
            nonempty_array(rooms) ? html::value_text(field(m, "distinct_rooms")) : "—";
        if (nonempty_array(rooms)) {
            room_text += " (";
            for (size_t i = 0; i < rooms.size(); ++i)
                room_text += (i ? ", " : "") + html::value_text(rooms[i]);
            room_text += ")";
        }
        rows.push_back(
            {html::text_cell(plan->label), html::json_cell(field(m, "distinct_frames")),
             html::json_cell(field(m, "distinct_ideal")),
             html::json_cell(field(m, "distinct_ratio")), html::text_cell(room_text),
             html::json_cell(field(m, "max_step_m")), html::json_cell(field(m, "max_heading_deg")),
             followable_cell(field(m, "followable")), html::json_cell(field(m, "spl")),
             html::json_cell(field(m, "length_m")), html::json_cell(field(m, "length_ratio")),
             html::json_cell(field(plan->json, "seconds"))});
    }
    return html::table(
        {"method", "distinct frames", "distinct ideal", "distinct ratio", "rooms", "max step (m)",
         "max heading (°)", "success", "SPL", "length (m)", "length ratio", "seconds"},
        rows, "Evaluation of every planner (from RUN/plans/*.json; thesis: 4/50, 3/50, 2/50)");
}

// The figures of one start/goal pair: each planner's route, then the pair's own figures.
std::string pair_figures(const RunFolder& run, ReportBuilder& b, const std::string& key,
                         const std::vector<const PlanFile*>& plans) {
    const PlanFile& first = *plans.front();
    const int points =
        field(first.json, "points").is_number() ? field(first.json, "points").get<int>() : 0;
    std::string figs;
    const auto thesis = [&](const char* id) {
        const int n = catalogue_figure(id).case_figure;
        return n < 0 ? std::string() : case_thesis(key, n);
    };
    const auto case_figure = [&](const char* id, const std::string& caption,
                                 const std::string& css = "") {
        return b.figure(case_figure_file(catalogue_figure(id), key), caption, thesis(id), css);
    };
    for (const PlanFile* plan : plans) {
        const std::string similarity = html::escape(plan->similarity);
        figs += b.figure(case_figure_file(catalogue_figure("route"), key, plan->label),
                         catalogue_caption("route", {{"method", html::escape(plan->method)},
                                                     {"similarity", similarity}}),
                         thesis("route"), "span");
    }
    const std::string points_text =
        points ? " (" + std::to_string(points) + " frames)" : std::string();
    figs += case_figure("route-ideal", catalogue_caption("route-ideal", {{"points", points_text}}),
                        "span");
    figs += case_figure("route-reconstructed", catalogue_caption("route-reconstructed"), "span");
    figs += case_figure(
        "overlay",
        catalogue_caption(
            "overlay",
            {{"map", run.has_floorplan ? "Floor plan" : "The camera tour seen from above"},
             {"step", html::value_text(PoseGraphOptions{}.max_step_m) + " m"}}));
    for (const char* id : {"distdiff", "neighbours-image", "neighbours-latent", "convergence"})
        figs += case_figure(id, catalogue_caption(id));
    return figs;
}

// One start/goal pair: its metrics table, figures and notes.
std::string pair_section(const RunFolder& run, ReportBuilder& b, const std::string& key) {
    const auto plans = run.plans_for(key);
    std::string out = "<section id=\"plan-" + html::escape(key) + "\">\n<h3>" +
                      html::escape(pair_title(key, *plans.front())) + "</h3>\n";
    out += plan_metrics_table(plans);
    const std::string figs = pair_figures(run, b, key, plans);
    if (!figs.empty()) out += "<div class=\"figures\">\n" + figs + "</div>\n";
    // The per-case figures are drawn from the lead plan, the thesis's method first.
    const PlanFile* lead =
        *std::min_element(plans.begin(), plans.end(), [](const PlanFile* a, const PlanFile* c) {
            return figure_preference(a->method) < figure_preference(c->method);
        });
    if (!nonempty_array(field(lead->json, "ideal_route")))
        out += b.note_html(
            key + ": the plans carry no ideal route: no ideal or reconstructed route strips.");
    return out + "</section>\n";
}

// For each method planned under more than one similarity: its routes' distinct frames per
// pair under each, and how many of them a robot could follow (thesis §7.2's feature-space
// remedy measured against pixels). "" when every plan used one similarity.
std::string similarity_comparison(const RunFolder& run) {
    std::map<std::string, std::map<std::string, std::vector<const PlanFile*>>> by_method;
    for (const auto& plan : run.plans) by_method[plan.method][plan.similarity].push_back(&plan);
    std::string out;
    for (const auto& [method, by_similarity] : by_method) {
        if (by_similarity.size() < 2) continue;
        std::vector<std::string> parts;
        for (const auto& [similarity, plans] : by_similarity) {
            std::string frames;
            int followable = 0, judged = 0;  // judged: plans with poses to tell followable by
            for (const PlanFile* plan : plans) {
                const json& m = field(plan->json, "metrics");
                frames += (frames.empty() ? "" : ", ") + plan->key + " " +
                          html::value_text(field(m, "distinct_frames"));
                judged += field(m, "followable").is_boolean();
                followable += field(m, "followable") == json(true);
            }
            parts.push_back(similarity + ": " + frames + " distinct frames" +
                            (judged ? ", followable on " + std::to_string(followable) + " of " +
                                          std::to_string(judged)
                                    : ""));
        }
        std::string joined;
        for (const auto& p : parts) joined += (joined.empty() ? "" : "; ") + p;
        out += "<p>" + html::escape(method) + " under each similarity — " + html::escape(joined) +
               ".</p>\n";
    }
    return out;
}

std::string navigation_section(const RunFolder& run, ReportBuilder& b) {
    std::string out = "<section id=\"navigation\">\n<h2>4. Navigation</h2>\n";
    out +=
        "<p>Routes planned as paths on the latent map between the encodings of two frames (thesis "
        "ch. 5–6). A "
        "route is the sequence of training frames nearest to the decoded path points (Eq 5.4). The "
        "three "
        "evaluations: distinct frames over the ideal route's, distance differences (neighbour "
        "minus random), "
        "and neighbour-distance distributions of the route against the ideal route; with poses, "
        "step length "
        "and heading change decide whether a robot could follow it (every step within " +
        limits_text() + ").</p>\n";
    if (run.plans.empty()) {
        out += b.note_html(
            "No plans in RUN/plans: nothing planned yet (latentmap plan --run RUN --case case1).");
        out += "</section>\n";
        return out;
    }
    if (run.data_found && !frames_usable(run))
        out += b.note_html(
            "The data set's frames are not PNG files at the model's size: no real-frame route "
            "strips.");
    if (!run.has_poses)
        out += b.note_html(
            "The data set has no poses: no overlay figures and no step, heading or length "
            "metrics.");
    else if (!run.has_floorplan)
        out += b.note_html(
            "The data set has no floor plan: overlays draw the routes on the camera tour seen from "
            "above.");
    out += similarity_comparison(run);
    for (const auto& key : run.plan_keys()) out += pair_section(run, b, key);
    out += "</section>\n";
    return out;
}

// "91 %" for 0.911; "—" for null.
std::string percent_text(const json& value) {
    if (!value.is_number()) return "—";
    char text[32];
    std::snprintf(text, sizeof text, "%.0f %%", 100.0 * value.get<double>());
    return text;
}

html::Cell percent_cell(const json& value) {
    return html::Cell{percent_text(value), value.is_number(), false, ""};
}

json graph_field(const json& planner, const char* name) {
    const json& graph = field(planner, "graph");
    return graph.is_object() ? field(graph, name) : k_null;
}

// The map-based planner (any but tour) with the highest SPL, else the highest success.
const json* best_map_planner(const json& bench) {
    const json* best = nullptr;
    auto score = [](const json& p) {
        const json& spl = field(p, "spl");
        const json& success = field(p, "followable_rate");
        return std::pair{spl.is_number() ? spl.get<double>() : -1.0,
                         success.is_number() ? success.get<double>() : -1.0};
    };
    for (const auto& p : field(bench, "planners"))
        if (field(p, "method") != "tour" && (!best || score(p) > score(*best))) best = &p;
    return best;
}

const json* planner_named(const json& bench, const std::string& name) {
    for (const auto& p : field(bench, "planners"))
        if (field(p, "method") == name) return &p;
    return nullptr;
}

// "; by localiser: latent 2 (3 near misses), …" (localise.h), or "" for older files.
std::string localisers_text(const json& novel) {
    const json& all = field(novel, "localisers");
    if (!all.is_object()) return "";
    std::string out = "; by localiser:";
    for (const auto& [name, l] : all.items()) {
        out +=
            " " + html::escape(name) + " " + html::escape(html::value_text(field(l, "localised")));
        if (l.contains("near_misses"))
            out += " (" + html::escape(html::value_text(l["near_misses"])) + " near misses)";
        out += ",";
    }
    out.pop_back();
    return out + " — a near miss finds a node within " + limits_text(2) + " of the view";
}

// " Of the N views with a tour frame within half both limits, P are localised." or "".
std::string inside_text(const json& novel) {
    if (!field(novel, "inside_half_limits").is_number()) return "";
    return " Of the " + html::escape(html::value_text(field(novel, "inside_half_limits"))) +
           " views with a tour frame within " + limits_text(0.5) + ", well inside the limits, " +
           html::escape(percent_text(field(novel, "localisation_rate_inside"))) + " are localised.";
}

// Localisation split by how much of the limits each view's nearest tour frame uses, or ""
// for older files.
std::string limit_share_table(const json& novel) {
    const json& bands = field(novel, "by_limit_share");
    if (!bands.is_array() || bands.empty()) return "";
    std::vector<std::vector<html::Cell>> rows;
    double from = 0;
    for (const auto& band : bands) {
        const double to = field(band, "up_to").is_number() ? band["up_to"].get<double>() : from;
        char range[48];
        std::snprintf(range, sizeof range, "%.0f–%.0f %%", 100 * from, 100 * to);
        const json& views = field(band, "views");
        const json& localised = field(band, "localised");
        const json rate = views.is_number() && views.get<int>() > 0 && localised.is_number()
                              ? json(localised.get<double>() / views.get<double>())
                              : k_null;
        rows.push_back({html::text_cell(range), html::json_cell(views), html::json_cell(localised),
                        percent_cell(rate)});
        from = to;
    }
    const PoseGraphOptions limits;
    char rule[160];
    std::snprintf(rule, sizeof rule,
                  "<code>house --novel</code> draws its views at least %g m from every tour pose "
                  "or turned %g° from the nearest",
                  k_novel_off_tour_m, k_novel_turn_deg);
    char share[128];
    std::snprintf(share, sizeof share, "the larger of its distance over %g m and its turn over %g°",
                  limits.max_step_m, limits.max_heading_deg);
    return "<p>" + std::string(rule) +
           ", so most localisable views sit near the limits' edge, where the frame found and a "
           "frame that would count are often a few tour steps apart. Split by the share of the "
           "limits the view's nearest tour frame uses (" +
           share + "):</p>\n" +
           html::table({"nearest tour frame uses", "views", "localised", "rate"}, rows,
                       "Localisation by " +
                           html::escape(html::value_text(field(novel, "localise"))) +
                           " (benchmark.json, \"novel.by_limit_share\")");
}

std::string novel_section(const json& bench) {
    const json& novel = bench["novel"];
    std::string out =
        "<h3>Starts and goals the tour has not seen</h3>\n<p>" +
        html::escape(html::value_text(field(novel, "views"))) +
        " novel views (<code>house --novel</code>, " + "drawn off the tour), of which " +
        html::escape(html::value_text(field(novel, "localisable"))) + " have a tour frame within " +
        limits_text() + " at all; localised by " +
        html::escape(html::value_text(field(novel, "localise"))) +
        " nearest frame: " + html::escape(html::value_text(field(novel, "localised"))) +
        " of those (" + html::escape(percent_text(field(novel, "localisation_rate"))) + ")" +
        localisers_text(novel) + "." + inside_text(novel) + " Routes run view → map → view over " +
        html::escape(html::value_text(field(novel, "pairs"))) +
        " random pairs of the localisable views; success and SPL count the " +
        html::escape(html::value_text(field(novel, "feasible_pairs"))) +
        " pairs that have a followable walk between their views at all.</p>\n";
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& p : field(novel, "planners"))
        rows.push_back({html::text_cell(benchmark_entry_name(bench, p)),
                        percent_cell(field(p, "success")), percent_cell(field(p, "spl"))});
    return out + limit_share_table(novel) +
           html::table({"method", "success", "SPL"}, rows,
                       "From novel views (benchmark.json, \"novel\")");
}

std::string ablation_section(const RunFolder& run, ReportBuilder& b) {
    if (!run.ablation) return "";
    std::string out = "<section id=\"ablation\">\n<h2>6. Ablation: what each part adds</h2>\n";
    out +=
        "<p>The same benchmark on each house for four maps: the thesis VAE's plain k-NN graph with "
        "the tour's "
        "edges (<code>graph-tour</code>); + shortcuts verified over a window of frames before they "
        "are trusted "
        "(<code>graph-verified</code>); + the time-contrastive term in training (<code>train "
        "--temporal</code>, "
        "plain graph); both. Localisation and the novel-view columns come from <code>benchmark "
        "--novel</code>: "
        "start and goal images rendered off the tour, each localised on the map by its nearest "
        "frame under "
        "the localiser the benchmark names (the demo's: <code>appearance</code>, small colour "
        "thumbnails and gradient-orientation histograms, each with a small image shift "
        "allowed); each run's section compares it with the learned latent and "
        "pixels.</p>\n";
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& house : (*run.ablation)["houses"])
        for (const auto& r : house["rows"])
            rows.push_back(
                {html::text_cell(html::value_text(field(house, "house"))),
                 html::text_cell(html::value_text(field(r, "row"))),
                 html::raw_cell("<code>" + html::escape(html::value_text(field(r, "method"))) +
                                "</code>"),
                 percent_cell(field(r, "success")), percent_cell(field(r, "spl")),
                 percent_cell(field(r, "success_shortcut")), percent_cell(field(r, "spl_shortcut")),
                 percent_cell(field(r, "shortcut_precision")),
                 percent_cell(field(r, "localisation")), percent_cell(field(r, "novel_success")),
                 percent_cell(field(r, "novel_spl"))});
    out += html::table({"house", "map", "planner", "success", "SPL", "success (shortcut pairs)",
                        "SPL (shortcut pairs)", "shortcut precision", "novel views localised",
                        "success from novel views", "SPL from novel views"},
                       rows, "Ablation (ablation.json)");
    const std::string fig = b.figure("ablation.png", catalogue_caption("ablation"),
                                     catalogue_figure("ablation").thesis);
    if (!fig.empty()) out += "<div class=\"figures\">\n" + fig + "</div>\n";
    return out + "</section>\n";
}

// For a benchmark matched under several similarities: how its decoded planners' rows are named.
std::string similarities_text(const json& bench, const json& names) {
    std::string out =
        "<p>The decoded planners appear once per similarity their routes were matched under, all "
        "from the same plans, each path point matched to its nearest frame:";
    const char* separator = " ";
    for (const auto& name : names) {
        const std::string similarity = html::value_text(name);
        const std::string row =
            benchmark_entry_name(bench, json{{"method", "PLANNER"}, {"similarity", similarity}});
        std::string how = similarity == "euclidean" ? "in pixels"
                          : similarity == "feature"
                              ? "in " + html::value_text(field(bench, "feature_space")) +
                                    " features (thesis §7.2)"
                          : similarity == "latent" ? "by its latent point, without decoding"
                                                   : "by " + similarity;
        out += separator;
        out += "<code>" + html::escape(row) + "</code> " + html::escape(how);
        separator = "; ";
    }
    return out +
           ". Graph planners route through the graph's own frames, which no similarity "
           "changes.</p>\n";
}

std::string benchmark_section(const RunFolder& run, ReportBuilder& b) {
    std::string out = "<section id=\"benchmark\">\n<h2>5. Benchmark</h2>\n";
    if (!run.benchmark) {
        out += b.note_html(
            "No benchmark.json: the planners were not benchmarked (latentmap benchmark --run "
            "RUN).");
        return out + "</section>\n";
    }
    const json& bench = *run.benchmark;
    out += "<p>Every planner on " + html::escape(html::value_text(field(bench, "pairs"))) +
           " random start/goal pairs (seed " +
           html::escape(html::value_text(field(bench, "seed"))) + ", " +
           html::escape(html::value_text(field(bench, "points"))) +
           " points per path), scored as navigation research does (Anderson et al. 2018): "
           "<b>success</b> = the route "
           "is followable (every step within " +
           limits_text() +
           "); <b>SPL</b> = success × ℓ / max(p, ℓ), ℓ "
           "the shortest "
           "followable walk through the pose graph, p the route's walked length. The <b>shortcut "
           "pairs</b> (" +
           html::escape(html::value_text(field(bench, "shortcut_pairs"))) +
           ") are those whose tour walk is at least 1.3 ℓ, where a map can beat the tour. "
           "<b>Shortcut precision</b>: "
           "the share of the planner's non-tour graph edges that join places within both limits. "
           "Medians for the "
           "rest; times are noisy on a shared machine.</p>\n";
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& planner : bench["planners"]) {
        rows.push_back({html::text_cell(benchmark_entry_name(bench, planner)),
                        percent_cell(field(planner, "followable_rate")),
                        percent_cell(field(planner, "spl")),
                        percent_cell(field(planner, "success_shortcut")),
                        percent_cell(field(planner, "spl_shortcut")),
                        percent_cell(graph_field(planner, "shortcut_precision")),
                        html::json_cell(graph_field(planner, "shortcuts")),
                        html::json_cell(field(planner, "median_distinct_ratio")),
                        html::json_cell(field(planner, "median_length_ratio")),
                        html::json_cell(field(planner, "ms_per_plan"))});
    }
    if (const json& names = field(bench, "similarities"); names.is_array() && names.size() > 1)
        out += similarities_text(bench, names);
    out += html::table({"method", "success", "SPL", "success (shortcut pairs)",
                        "SPL (shortcut pairs)", "shortcut precision", "non-tour edges",
                        "median distinct ratio", "median length ratio", "ms per plan"},
                       rows, "Planners over random pairs (benchmark.json)");
    if (field(bench, "novel").is_object()) out += novel_section(bench);
    const std::string fig = b.figure("benchmark.png", catalogue_caption("benchmark"),
                                     catalogue_figure("benchmark").thesis);
    if (!fig.empty()) out += "<div class=\"figures\">\n" + fig + "</div>\n";
    return out + "</section>\n";
}

std::string run_card_section(const RunFolder& run, const json& versions) {
    std::string out = "<section id=\"run-card\">\n<h2>Run card</h2>\n";
    std::vector<std::pair<std::string, json>> items;
    flatten(run.config, "", items);
    std::vector<std::vector<html::Cell>> rows;
    for (const auto& [key, value] : items)
        rows.push_back({html::Cell{key, false, false, "key"}, html::json_cell(value)});
    if (rows.empty())
        out += "<p class=\"note\">No config.json in the run: parameters unknown.</p>\n";
    else
        out += html::table({"parameter", "value"}, rows, "Parameters (config.json)", false);
    std::vector<std::vector<html::Cell>> ids = {
        {html::text_cell("training seed"), html::json_cell(field(run.config, "seed"))},
        {html::text_cell("benchmark seed"),
         html::json_cell(run.benchmark ? field(*run.benchmark, "seed") : k_null)},
        {html::text_cell("data hash"),
         html::raw_cell("<code>" + html::escape(html::value_text(field(run.config, "data_hash"))) +
                        "</code>")},
        {html::text_cell("revision"),
         html::raw_cell("<code>" + html::escape(lm::source_revision()) + "</code>")},
    };
    out += html::table({"", "value"}, ids, "Seeds and identity", false);
    std::vector<std::vector<html::Cell>> libs;
    for (auto it = versions.begin(); it != versions.end(); ++it)
        libs.push_back({html::text_cell(it.key()), html::text_cell(it.value().get<std::string>())});
    out += html::table({"library", "version"}, libs, "Built with");
    out +=
        "<p class=\"note\">Every file of the run with its size and SHA-256 is listed in "
        "<code>manifest.json</code>; "
        "the headline table for a review is <code>summary.md</code>.</p>\n";
    return out + "</section>\n";
}

std::string md_cell(const json& value) {
    return html::value_text(value);
}

// " (P of the N views within 0.25 m and 15°)" or "" for older files.
std::string inside_markdown(const json& novel) {
    if (!field(novel, "inside_half_limits").is_number()) return "";
    return " (" + percent_text(field(novel, "localisation_rate_inside")) + " of the " +
           md_cell(field(novel, "inside_half_limits")) + " within " + limits_text(0.5) + ")";
}

std::string summary_markdown(const RunFolder& run) {
    std::string md = "### latentmap run `" + run.name + "` (revision `" +
                     std::string(lm::source_revision()) + "`)\n\n";
    md += "| run | `" + run.name + "` |\n|---|---:|\n";
    if (run.data_found) md += "| frames | " + std::to_string(run.frame_files.size()) + " |\n";
    md += "| latent size | " + html::number(run.latent_size()) + " |\n";
    if (!run.history.empty()) {
        const auto& last = run.history.back();
        md += "| epochs | " + html::number(last.epoch) + " |\n";
        md += "| final loss (−ELBO, nats) | " + html::number(last.loss) + " |\n";
        md += "| reconstruction / KL | " + html::number(last.reconstruction) + " / " +
              html::number(last.kl) + " |\n";
        md += "| training time (s) | " + html::number(run.training_seconds()) + " |\n";
    }
    const json& hash = field(run.config, "data_hash");
    if (hash.is_string()) md += "| data hash | `" + hash.get<std::string>().substr(0, 12) + "` |\n";
    if (!run.plans.empty()) {
        md +=
            "\n| route | method | distinct frames | distinct ratio | followable | max step (m) | "
            "length ratio |\n";
        md += "|---|---|---:|---:|---|---:|---:|\n";
        for (const auto& plan : run.plans) {
            const json& m = field(plan.json, "metrics");
            md += "| " + plan.key + " | " + plan.label + " | " +
                  md_cell(field(m, "distinct_frames")) + "/" + md_cell(field(m, "distinct_ideal")) +
                  " | " + md_cell(field(m, "distinct_ratio")) + " | " +
                  md_cell(field(m, "followable")) + " | " + md_cell(field(m, "max_step_m")) +
                  " | " + md_cell(field(m, "length_ratio")) + " |\n";
        }
    }
    if (run.benchmark) {
        md += "\n| planner (" + md_cell(field(*run.benchmark, "pairs")) + " pairs; " +
              md_cell(field(*run.benchmark, "shortcut_pairs")) +
              " shortcut pairs) | success | SPL | success, shortcut pairs | SPL, shortcut pairs | "
              "shortcut precision | "
              "median distinct ratio | median length ratio | ms/plan |\n";
        md += "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for (const auto& p : (*run.benchmark)["planners"])
            md += "| " + md_cell(benchmark_entry_name(*run.benchmark, p)) + " | " +
                  percent_text(field(p, "followable_rate")) + " | " +
                  percent_text(field(p, "spl")) + " | " +
                  percent_text(field(p, "success_shortcut")) + " | " +
                  percent_text(field(p, "spl_shortcut")) + " | " +
                  percent_text(graph_field(p, "shortcut_precision")) + " | " +
                  md_cell(field(p, "median_distinct_ratio")) + " | " +
                  md_cell(field(p, "median_length_ratio")) + " | " +
                  md_cell(field(p, "ms_per_plan")) + " |\n";
        const json& novel = field(*run.benchmark, "novel");
        if (novel.is_object()) {
            md += "\nNovel views: " + md_cell(field(novel, "views")) + ", " +
                  md_cell(field(novel, "localisable")) + " localisable, localisation " +
                  percent_text(field(novel, "localisation_rate")) + inside_markdown(novel) +
                  ".\n\n";
            md += "| planner, from novel views | success | SPL |\n|---|---:|---:|\n";
            for (const auto& p : field(novel, "planners"))
                md += "| " + md_cell(benchmark_entry_name(*run.benchmark, p)) + " | " +
                      percent_text(field(p, "success")) + " | " + percent_text(field(p, "spl")) +
                      " |\n";
        }
    }
    md += "\nFull report: `report/index.html`.\n";
    return md;
}

json manifest_json(const RunFolder& run, const json& versions) {
    json files = json::array();
    std::vector<fs::path> paths;
    for (const auto& entry : fs::recursive_directory_iterator(run.dir)) {
        if (!entry.is_regular_file()) continue;
        const fs::path relative = fs::relative(entry.path(), run.dir);
        const std::string name = entry.path().filename().string();
        if (relative == "manifest.json" || (!name.empty() && name[0] == '.'))
            continue;  // itself, temporaries
        paths.push_back(relative);
    }
    std::sort(paths.begin(), paths.end(), [](const fs::path& a, const fs::path& b) {
        return natural_less(a.string(), b.string());
    });
    for (const auto& relative : paths)
        files.push_back({{"path", relative.generic_string()},
                         {"bytes", fs::file_size(run.dir / relative)},
                         {"sha256", sha256_file(run.dir / relative)}});
    json seeds = json::object();
    seeds["train"] = field(run.config, "seed");
    seeds["benchmark"] = run.benchmark ? field(*run.benchmark, "seed") : k_null;
    return {{"run", run.name},
            {"revision", lm::source_revision()},
            {"parameters", run.config},
            {"seeds", seeds},
            {"data", field(run.config, "data")},
            {"data_hash", field(run.config, "data_hash")},
            {"versions", versions},
            {"report", "report/index.html"},
            {"files", files}};
}

// The report's sections in order, then any figure of RUN/figures that no section claimed.
std::string report_body(const RunFolder& run, ReportBuilder& b, const json& versions) {
    std::string body;
    body += data_section(run, b);
    body += training_section(run, b);
    body += map_section(run, b);
    body += navigation_section(run, b);
    body += benchmark_section(run, b);
    body += ablation_section(run, b);
    // Figures in RUN/figures that no section claimed are still shown.
    std::string extra;
    for (const auto& file : run.figures)
        if (std::find(b.used().begin(), b.used().end(), file) == b.used().end())
            extra += b.figure(file, "A figure of the run outside the catalogue.", "");
    if (!extra.empty())
        body += "<section id=\"other\">\n<h2>Other figures</h2>\n<div class=\"figures\">\n" +
                extra + "</div>\n</section>\n";
    body += run_card_section(run, versions);
    return body;
}

// throws InputError naming the first figure the report needs and RUN/figures lacks.
void require_figures(const RunFolder& run, const ReportBuilder& b, const fs::path& run_dir) {
    if (b.missing().empty()) return;
    std::string others;
    for (size_t i = 1; i < b.missing().size(); ++i) others += (i > 1 ? ", " : "") + b.missing()[i];
    throw_input_error(run.figure_path(b.missing().front()).string(),
                      "missing figure that the report references" +
                          (others.empty() ? std::string() : " (also missing: " + others + ")") +
                          "; run `latentmap figures --run " + run_dir.string() + "` first");
}

// Title, headline numbers and contents.
std::string report_header(const RunFolder& run) {
    std::string head = "<header>\n<h1>latentmap report: " + html::escape(run.name) + "</h1>\n";
    head +=
        "<p class=\"subtitle\">A representation map of a camera tour learned by a variational "
        "autoencoder, and "
        "routes planned on it — after <i>Learning a Representation Map for Robot Navigation using "
        "Deep "
        "Variational Autoencoder</i>. Revision <code>" +
        std::string(lm::source_revision()) + "</code>.</p>\n";
    head += "<div class=\"headline\">";
    if (run.data_found) head += headline_item("frames", std::to_string(run.frame_files.size()));
    if (run.latent_size() > 0)
        head += headline_item("latent size", std::to_string(run.latent_size()));
    if (!run.history.empty()) {
        head += headline_item("epochs", html::number(run.history.back().epoch));
        head += headline_item("final −ELBO", html::number(run.history.back().loss));
    }
    head += headline_item("plans", std::to_string(run.plans.size()));
    if (run.benchmark) {
        if (const json* best = best_map_planner(*run.benchmark)) {
            head += headline_item("best map planner", benchmark_entry_name(*run.benchmark, *best));
            head += headline_item("its success", percent_text(field(*best, "followable_rate")));
            head += headline_item("its SPL", percent_text(field(*best, "spl")));
        }
        if (const json* tour = planner_named(*run.benchmark, "tour")) {
            head += headline_item("tour's success", percent_text(field(*tour, "followable_rate")));
            head += headline_item("tour's SPL", percent_text(field(*tour, "spl")));
        }
    }
    head += "</div>\n";
    head +=
        "<nav class=\"toc\"><a href=\"#data\">1. Data set</a><a href=\"#training\">2. "
        "Training</a><a href=\"#map\">3. The "
        "map</a><a href=\"#navigation\">4. Navigation</a><a href=\"#benchmark\">5. Benchmark</a>" +
        std::string(run.ablation ? "<a href=\"#ablation\">6. Ablation</a>" : "") +
        "<a href=\"#run-card\">Run card</a></nav>\n</header>\n";
    return head;
}

// Copies every image the page shows next to it, so RUN/report/ is one self-contained folder.
void copy_images(const RunFolder& run, ReportBuilder& b, const fs::path& report_dir) {
    std::error_code ec;
    fs::remove_all(report_dir / "img", ec);
    for (const auto& file : b.used())
        write_file_atomic(report_dir / "img" / file, read_file(run.figure_path(file)));
    for (const auto& file : b.svgs())
        write_file_atomic(report_dir / "img" / file, read_file(run.figure_path(file)));
    for (const auto& [source, name] : b.frame_copies())
        write_file_atomic(report_dir / "img" / name, read_file(source));
}

// The page with every image embedded as a data URI.
std::string single_file_page(const std::string& page, const RunFolder& run, ReportBuilder& b) {
    std::string single = page;
    auto embed = [&](const std::string& name, const fs::path& source) {
        const std::string needle = "src=\"img/" + html::escape(name) + "\"";
        std::string mime = "image/png";
        const std::string ext = source.extension().string();
        if (ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" || ext == ".JPEG") mime = "image/jpeg";
        const std::string uri =
            "src=\"data:" + mime + ";base64," + html::base64(read_file(source)) + "\"";
        for (size_t at = single.find(needle); at != std::string::npos;
             at = single.find(needle, at + uri.size()))
            single.replace(at, needle.size(), uri);
    };
    for (const auto& file : b.used()) embed(file, run.figure_path(file));
    for (const auto& [source, name] : b.frame_copies()) embed(name, source);
    return single;
}

}  // namespace

ReportResult write_report(const fs::path& run_dir, const ReportOptions& options) {
    const RunFolder run = read_run_folder(run_dir);
    const json versions = html::library_versions();
    ReportBuilder b(run);
    const std::string body = report_body(run, b, versions);
    require_figures(run, b, run_dir);
    const std::string footer = "Written by <code>latentmap report</code> " +
                               std::string(lm::program_version()) + " (" + lm::source_revision() +
                               ") from <code>" + html::escape(run.dir.string()) + "</code>.";
    const std::string page = html::page_begin("latentmap report: " + run.name) +
                             report_header(run) + body + html::page_end(footer);
    const fs::path report_dir = run.report_dir();
    copy_images(run, b, report_dir);
    ReportResult result;
    result.index = report_dir / "index.html";
    write_file_atomic(result.index, page);
    if (options.single_file) {
        result.single_file = report_dir / "report-single.html";
        write_file_atomic(result.single_file, single_file_page(page, run, b));
    }
    result.summary = run.summary_file();
    write_file_atomic(result.summary, summary_markdown(run));
    result.manifest = run.manifest_file();
    write_json_atomic(result.manifest, manifest_json(run, versions));
    result.figures = b.used();
    result.notes = b.notes();
    return result;
}

}  // namespace lm
