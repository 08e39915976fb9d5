// Builders for the model figures: loss, latent grid, prior samples, reconstructions, architecture.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/common/error.h"
#include "core/common/files.h"
#include "render/figures/figures.h"
#include "render/figures/figures_common.h"
#include "render/figures/kmeans.h"

namespace lm {

Image8 tile_from_row(const float* chw, const TileShape& shape) {
    Image8 out(shape.width, shape.height, shape.channels == 1 ? 1 : 3);
    const int plane = shape.width * shape.height;
    for (int y = 0; y < shape.height; ++y)
        for (int x = 0; x < shape.width; ++x)
            for (int c = 0; c < out.channels; ++c) {
                const float v = chw[c * plane + y * shape.width + x];
                out.at(x, y, c) =
                    static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
            }
    return out;
}

void save_figure(const std::filesystem::path& path, const FigureSpec& spec, const PngText& text) {
    PngOptions options;
    options.compression_level =
        2;  // large mosaics: with SUB/UP filters ~20% faster than level 4, ~10% more bytes
    options.text = text;
    if (!options.text.count("figure")) options.text["figure"] = path.stem().string();
    write_png(path, render_figure(spec), options);
}

void save_figure_svg(const std::filesystem::path& path, const FigureSpec& spec,
                     const PngText& text) {
    PngText metadata = text;
    if (!metadata.count("figure")) metadata["figure"] = path.stem().string();
    write_file_atomic(path, render_figure_svg(spec, metadata.at("figure"), metadata));
}

std::string thousands(std::int64_t v) {
    std::string digits = std::to_string(v < 0 ? -v : v), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return v < 0 ? "-" + out : out;
}

std::string fixed(double v, int decimals) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
    std::string s = buffer;
    if (s == "-0" || s.rfind("-0.", 0) == 0) {  // no "-0.00"
        bool zero = true;
        for (char c : s)
            if (c >= '1' && c <= '9') zero = false;
        if (zero) s = s.substr(1);
    }
    return s;
}

std::string subscript(int v) {
    static const char* k_digits[] = {"₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"};
    std::string out;
    for (char c : std::to_string(v)) out += k_digits[c - '0'];
    return out;
}

PanelSpec pixel_panel(double width, double height) {
    PanelSpec p;
    p.fixed_plot_w = width;
    p.fixed_plot_h = height;
    p.x.min = 0;
    p.x.max = width;
    p.y.min = 0;
    p.y.max = height;
    p.y.inverted = true;
    p.x.nice_limits = p.y.nice_limits = false;
    p.x.visible = p.y.visible = false;
    p.frame = false;
    p.clip = false;
    return p;
}

PanelSpec tile_grid_panel(const std::vector<Image8>& tiles, int columns, const TileGridLayout& g) {
    const int rows = (int(tiles.size()) + columns - 1) / columns;
    const double cell_w = g.tile_w + g.pad, cell_h = g.tile_h + g.pad + g.caption;
    PanelSpec p = pixel_panel(columns * cell_w - g.pad, rows * cell_h - g.pad);
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const int r = int(i) / columns, c = int(i) % columns;
        TileSpec t;
        t.image = tiles[i];
        t.x0 = c * cell_w;
        t.x1 = t.x0 + g.tile_w;
        t.y0 = r * cell_h;
        t.y1 = t.y0 + g.tile_h;
        t.filter = Filter::linear;
        p.tiles.push_back(std::move(t));
    }
    return p;
}

// ---- loss ----------------------------------------------------------------------------------

LossRange loss_y_range(const std::vector<std::vector<double>>& series) {
    LossRange r;
    double first = -1e300, lo = 1e300, hi = -1e300;
    for (const auto& values : series) {
        if (values.size() < 3) return r;  // too few epochs to call one an outlier
        first = std::max(first, values.front());
        for (std::size_t i = 1; i < values.size(); ++i)
            lo = std::min(lo, values[i]), hi = std::max(hi, values[i]);
    }
    if (series.empty()) return r;
    // Axis from min(lo, first-epoch minimum) to first: the rest spans (hi - lo) of it.
    double first_low = lo;
    for (const auto& values : series) first_low = std::min(first_low, values.front());
    const double spread = std::max(hi - lo, 1e-9 * std::max(1.0, std::fabs(hi)));
    if (first - first_low > 3 * spread && first > hi) {
        r.first_left_out = true;
        r.lo = lo;
        r.hi = hi;
    }
    return r;
}

namespace {
// Fixes a panel's y axis to the rows after the first, with a little room around them.
void leave_out_first(PanelSpec& p, const LossRange& r) {
    const double pad = 0.06 * std::max(r.hi - r.lo, 1e-9);
    p.y.min = r.lo - pad;
    p.y.max = r.hi + pad;
    p.y.nice_limits = false;
    LabelSpec l;
    l.text = "epoch 1 above the axis";
    l.at = {p.lines.front().points.front().x, *p.y.max};
    l.offset_px = {4, 4};
    l.halign = HAlign::left;
    l.valign = VAlign::top;
    l.size = 10;
    l.color = palette::k_muted;
    l.background = with_alpha(palette::k_white, 0.8);
    p.labels.push_back(l);
}
}  // namespace

FigureSpec loss_figure(const std::vector<EpochRow>& history, bool log_y) {
    FigureSpec f;
    f.width = 1100;
    f.height = 440;
    f.title = "Training loss (negative ELBO per image)";
    PanelSpec left, right, adversarial;
    left.title = "loss and reconstruction";
    right.title = "KL divergence";
    adversarial.title = "discriminator loss";
    for (PanelSpec* p : {&left, &right, &adversarial}) {
        p->x.label = "epoch";
        p->y.label = log_y ? "nats per image (log scale)" : "nats per image";
        p->y.scale = log_y ? AxisScale::log : AxisScale::linear;
        p->y.grid = true;
    }
    LineSpec loss, recon, kl, temporal, discriminator;
    loss.legend = "loss";
    loss.color = palette::k_blue;
    recon.legend = "reconstruction";
    recon.color = palette::k_green;
    recon.dash = {7, 4};
    kl.legend = "KL";
    kl.color = palette::k_red;
    temporal.legend = "temporal term";
    temporal.color = palette::k_orange;
    temporal.dash = {3, 3};
    discriminator.legend = "discriminator (real vs made)";
    discriminator.color = palette::k_orange;
    for (const auto& row : history) {
        loss.points.push_back({double(row.epoch), row.loss});
        recon.points.push_back({double(row.epoch), row.reconstruction});
        kl.points.push_back({double(row.epoch), row.kl});
        if (row.temporal) temporal.points.push_back({double(row.epoch), *row.temporal});
        if (row.discriminator)
            discriminator.points.push_back({double(row.epoch), *row.discriminator});
    }
    if (history.size() < 30)
        loss.marker_radius = recon.marker_radius = kl.marker_radius = temporal.marker_radius =
            discriminator.marker_radius = 2.5;
    left.lines = {loss, recon};
    right.lines = {kl};
    if (!temporal.points.empty()) {
        right.title = "KL divergence and temporal term";
        right.lines.push_back(temporal);
    }
    const bool with_discriminator = !discriminator.points.empty();
    if (with_discriminator) adversarial.lines = {discriminator};
    std::vector<std::string> left_out;
    for (PanelSpec* p : {&left, &right, &adversarial}) {
        if (p->lines.empty()) continue;
        std::vector<std::vector<double>> values;
        for (const LineSpec& l : p->lines) {
            values.emplace_back();
            for (const Vec2& v : l.points) values.back().push_back(v.y);
        }
        const LossRange range = log_y ? LossRange{} : loss_y_range(values);
        if (!range.first_left_out) continue;
        leave_out_first(*p, range);
        for (const LineSpec& l : p->lines)
            left_out.push_back(l.legend + " " + fixed(l.points.front().y, 0));
    }
    if (!left_out.empty()) {
        f.note = "Epoch 1 is left out of the y axes (";
        for (std::size_t i = 0; i < left_out.size(); ++i) f.note += (i ? ", " : "") + left_out[i];
        f.note += " nats) so that the later epochs can be read.";
    }
    f.panels = {left, right};
    if (with_discriminator) {
        f.width = 1500;
        f.panels.push_back(adversarial);
    }
    return f;
}

// ---- grid ----------------------------------------------------------------------------------

double normal_quantile(double p) {
    LM_CHECK(p > 0 && p < 1, "normal_quantile needs 0 < p < 1");
    double lo = -40, hi = 40;
    for (int i = 0; i < 200; ++i) {
        const double mid = (lo + hi) / 2;
        const double cdf = 0.5 * std::erfc(-mid / std::sqrt(2.0));
        (cdf < p ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
}

std::vector<double> grid_values(const GridOptions& o) {
    LM_CHECK(o.n >= 1, "grid needs n >= 1");
    std::vector<double> v(o.n);
    for (int i = 0; i < o.n; ++i) {
        const double t = o.n == 1 ? 0.5 : double(i) / (o.n - 1);
        const double p = o.lo + (o.hi - o.lo) * t;
        v[i] = o.mapping == GridMapping::inverse_cdf ? normal_quantile(p) : p;
    }
    return v;
}

MatrixRf grid_latents(int latent_dim, const GridOptions& o) {
    LM_CHECK(o.dim_a >= 0 && o.dim_a < latent_dim && o.dim_b >= 0 && o.dim_b < latent_dim &&
                 o.dim_a != o.dim_b,
             "grid dims must be two different latent dimensions");
    const std::vector<double> v = grid_values(o);
    MatrixRf z = MatrixRf::Zero(o.n * o.n, latent_dim);
    for (int r = 0; r < o.n; ++r)
        for (int c = 0; c < o.n; ++c) {
            z(r * o.n + c, o.dim_a) = float(v[c]);
            z(r * o.n + c, o.dim_b) = float(v[o.n - 1 - r]);  // top row holds the largest value
        }
    return z;
}

namespace {
// Tiles averaged over 4×4 blocks before clustering: 16× less work, and the decoded images
// are smooth, so the clusters barely change.
std::vector<float> cluster_features(const float* chw, const TileShape& shape) {
    const int b = 4, w = std::max(1, shape.width / b), h = std::max(1, shape.height / b),
              plane = shape.width * shape.height;
    std::vector<float> out(std::size_t(w) * h * shape.channels, 0.f);
    for (int c = 0; c < shape.channels; ++c)
        for (int y = 0; y < h * b && y < shape.height; ++y)
            for (int x = 0; x < w * b && x < shape.width; ++x)
                out[(std::size_t(c) * h + y / b) * w + x / b] +=
                    chw[c * plane + y * shape.width + x] / float(b * b);
    return out;
}
}  // namespace

GridFigure grid_figure_from_images(const MatrixRf& decoded, const TileShape& shape,
                                   const GridOptions& o) {
    LM_CHECK(decoded.rows() == o.n * o.n && decoded.cols() == shape.size(),
             "grid: n*n decoded images of the tile shape");
    GridFigure out;
    std::vector<Image8> tiles;
    std::vector<std::vector<float>> vectors;
    for (int i = 0; i < decoded.rows(); ++i) {
        tiles.push_back(tile_from_row(decoded.row(i).data(), shape));
        vectors.push_back(cluster_features(decoded.row(i).data(), shape));
    }
    TileGridLayout g;
    g.tile_w = shape.width * o.scale;
    g.tile_h = shape.height * o.scale;
    g.pad = 2;
    g.caption = 0;
    PanelSpec p = tile_grid_panel(tiles, o.n, g);
    // Axis values at the tile centres, labelled with the latent coordinate.
    const std::vector<double> v = grid_values(o);
    p.x.visible = p.y.visible = true;
    p.x.label = "z" + subscript(o.dim_a + 1);
    p.y.label = "z" + subscript(o.dim_b + 1);
    for (int i = 0; i < o.n; ++i) {
        p.x.custom_ticks.push_back(i * (g.tile_w + g.pad) + g.tile_w / 2.0);
        p.x.custom_labels.push_back(fixed(v[i], 2));
        p.y.custom_ticks.push_back(i * (g.tile_h + g.pad) + g.tile_h / 2.0);
        p.y.custom_labels.push_back(fixed(v[o.n - 1 - i], 2));
    }
    if (o.representatives > 0) {
        const KMeansResult km = kmeans(vectors, o.representatives, o.seed);
        out.representatives = cluster_medoids(vectors, km.labels, int(km.centroids.size()));
        std::sort(out.representatives.begin(), out.representatives.end());
        for (int index : out.representatives) {
            const int r = index / o.n, c = index % o.n;
            ShapeSpec circle;
            circle.kind = ShapeKind::circle;
            circle.points = {
                {c * (g.tile_w + g.pad) + g.tile_w / 2.0, r * (g.tile_h + g.pad) + g.tile_h / 2.0}};
            circle.radius_px = g.tile_w * 0.5 - 1;
            circle.stroke = palette::k_red;
            circle.stroke_width = 3;
            p.shapes.push_back(circle);
        }
    }
    FigureSpec& f = out.spec;
    f.title =
        "Decoded latent grid over z" + subscript(o.dim_a + 1) + ", z" + subscript(o.dim_b + 1);
    std::string note_text;
    if (o.mapping == GridMapping::inverse_cdf) {
        char buffer[160];
        std::snprintf(buffer, sizeof buffer,
                      "values = Φ⁻¹(linspace(%.2f, %.2f, %d)); other dimensions 0.", o.lo, o.hi,
                      o.n);
        note_text = buffer;
    } else {
        char buffer[160];
        std::snprintf(buffer, sizeof buffer,
                      "values = linspace(%.2f, %.2f, %d); other dimensions 0.", o.lo, o.hi, o.n);
        note_text = buffer;
    }
    if (o.representatives > 0)
        note_text += " Circled: medoids of " + std::to_string(out.representatives.size()) +
                     " k-means clusters of the decoded images.";
    f.note = note_text;
    f.panels = {p};
    fit_figure(f);
    return out;
}

GridFigure grid_figure(const LatentDecoder& decoder, const TileShape& shape,
                       const GridOptions& options) {
    LM_CHECK(decoder.output_dim() == shape.size(),
             "grid: decoder output does not match the tile shape");
    return grid_figure_from_images(decoder.decode(grid_latents(decoder.latent_dim(), options)),
                                   shape, options);
}

// ---- samples and reconstructions -------------------------------------------------------------

MatrixRf prior_samples(int latent_dim, int count, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> normal(0.f, 1.f);
    MatrixRf z(count, latent_dim);
    for (int i = 0; i < count; ++i)
        for (int j = 0; j < latent_dim; ++j) z(i, j) = normal(rng);
    return z;
}

FigureSpec samples_figure(const MatrixRf& decoded, const TileShape& shape, int columns, int scale) {
    std::vector<Image8> tiles;
    for (int i = 0; i < decoded.rows(); ++i)
        tiles.push_back(tile_from_row(decoded.row(i).data(), shape));
    TileGridLayout g;
    g.tile_w = shape.width * scale;
    g.tile_h = shape.height * scale;
    g.pad = 4;
    g.caption = 0;
    FigureSpec f;
    f.title = "Samples from the prior: decoded z ~ N(0, I)";
    f.panels = {tile_grid_panel(tiles, std::max(1, columns), g)};
    fit_figure(f);
    return f;
}

FigureSpec reconstructions_figure(const MatrixRf& frames, const MatrixRf& reconstructions,
                                  const std::vector<int>& frame_numbers, const TileShape& shape,
                                  int scale) {
    LM_CHECK(frames.rows() == reconstructions.rows(), "reconstructions: one per frame");
    TileBlock real, recon;
    real.title = "frames";
    recon.title = "reconstructions (encoder mean → decoder)";
    for (int i = 0; i < frames.rows(); ++i) {
        real.tiles.push_back(tile_from_row(frames.row(i).data(), shape));
        recon.tiles.push_back(tile_from_row(reconstructions.row(i).data(), shape));
        const std::string caption =
            i < int(frame_numbers.size()) ? "#" + std::to_string(frame_numbers[i]) : "";
        real.captions.push_back(caption);
        recon.captions.push_back(caption);
    }
    const int columns = std::min<int>(10, std::max<int>(1, int(frames.rows())));
    FigureSpec f =
        route_strip_figure("Frames and their reconstructions", {real, recon}, columns, scale);
    return f;
}

FigureSpec reconstructions_compare_figure(const MatrixRf& frames,
                                          const std::vector<ReconstructionRow>& rows,
                                          const std::vector<int>& frame_numbers,
                                          const TileShape& shape, int scale) {
    std::vector<TileBlock> blocks(rows.size() + 1);
    blocks[0].title = "frames";
    for (std::size_t r = 0; r < rows.size(); ++r) {
        LM_CHECK(rows[r].images.rows() == frames.rows(), "reconstructions-compare: one per frame");
        blocks[r + 1].title = rows[r].title;
    }
    for (int i = 0; i < frames.rows(); ++i) {
        const std::string caption =
            i < int(frame_numbers.size()) ? "#" + std::to_string(frame_numbers[i]) : "";
        blocks[0].tiles.push_back(tile_from_row(frames.row(i).data(), shape));
        blocks[0].captions.push_back(caption);
        for (std::size_t r = 0; r < rows.size(); ++r) {
            blocks[r + 1].tiles.push_back(tile_from_row(rows[r].images.row(i).data(), shape));
            blocks[r + 1].captions.push_back(caption);
        }
    }
    const int columns = std::min<int>(10, std::max<int>(1, int(frames.rows())));
    return route_strip_figure("Frames and each model's reconstructions", blocks, columns, scale);
}

// ---- architecture --------------------------------------------------------------------------

namespace {
std::string shape_text(const std::vector<int>& shape) {
    std::string s;
    for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? "×" : "") + std::to_string(shape[i]);
    return s.empty() ? "—" : s;
}

// The architecture panel's drawing steps: two columns of boxes joined by arrows.
class ArchitecturePanel {
  public:
    static constexpr double box_w = 360, box_h = 44, gap = 18, column_gap = 90, header = 34;

    explicit ArchitecturePanel(std::size_t rows)
        : panel_(pixel_panel(2 * box_w + column_gap, header + rows * (box_h + gap))) {}

    // A box at (x, y) with a title line and a muted detail line.
    void box(double x, double y, Rgba fill, const std::string& line1, const std::string& line2) {
        ShapeSpec s;
        s.kind = ShapeKind::rect;
        s.points = {{x, y}, {x + box_w, y + box_h}};
        s.fill = fill;
        s.stroke = {90, 90, 90, 255};
        s.stroke_width = 1;
        panel_.shapes_below.push_back(s);
        LabelSpec a;
        a.text = line1;
        a.at = {x + 10, y + box_h * 0.34};
        a.size = 12;
        a.halign = HAlign::left;
        panel_.labels.push_back(a);
        LabelSpec b = a;
        b.text = line2;
        b.at = {x + 10, y + box_h * 0.72};
        b.size = 11;
        b.color = palette::k_muted;
        panel_.labels.push_back(b);
    }

    void arrow(Vec2 a, Vec2 b) {
        ShapeSpec s;
        s.kind = ShapeKind::arrow;
        s.points = {a, b};
        s.stroke = {90, 90, 90, 255};
        s.stroke_width = 1.4;
        panel_.shapes.push_back(s);
    }

    // A column at x0: a heading with the part's parameters, a first box (the input), then one
    // box per layer, each below an arrow. Returns the last box's top.
    double column(double x0, const std::string& name, const std::vector<const LayerSummary*>& part,
                  Rgba fill, const std::string& first_line, const std::string& first_detail,
                  std::int64_t total) {
        LabelSpec h;
        h.text = name + " — " + thousands(total) + " parameters";
        h.at = {x0 + box_w / 2, header / 2};
        h.size = 13;
        panel_.labels.push_back(h);
        double y = header;
        box(x0, y, lighten(palette::k_muted, 0.85), first_line, first_detail);
        for (const LayerSummary* l : part) {
            arrow({x0 + box_w / 2, y + box_h}, {x0 + box_w / 2, y + box_h + gap});
            y += box_h + gap;
            const std::string title = l->description.empty() ? l->name : l->description;
            box(x0, y, fill, title,
                "output " + shape_text(l->output_shape) + "   ·   " + thousands(l->parameters) +
                    " parameters");
        }
        return y;
    }

    // The sampled code links the encoder's last box (top at enc_end) to the decoder's first:
    // an elbow connector ending in an arrow.
    void link(double enc_end) {
        const double mid = box_w + column_gap / 2;
        ShapeSpec elbow;
        elbow.kind = ShapeKind::polyline;
        elbow.points = {
            {box_w, enc_end + box_h / 2}, {mid, enc_end + box_h / 2}, {mid, header + box_h / 2}};
        elbow.stroke = {90, 90, 90, 255};
        elbow.stroke_width = 1.4;
        panel_.shapes.push_back(elbow);
        arrow({mid, header + box_h / 2}, {box_w + column_gap, header + box_h / 2});
    }

    const PanelSpec& panel() const { return panel_; }

  private:
    PanelSpec panel_;
};
}  // namespace

FigureSpec architecture_figure(const std::vector<LayerSummary>& layers,
                               const std::vector<int>& input_shape) {
    std::vector<const LayerSummary*> encoder, decoder;
    std::int64_t enc_params = 0, dec_params = 0;
    for (const auto& l : layers) {
        if (l.part == "decoder") {
            decoder.push_back(&l);
            dec_params += l.parameters;
        } else {
            encoder.push_back(&l);
            enc_params += l.parameters;
        }
    }
    ArchitecturePanel p(std::max(encoder.size() + 1, decoder.size() + 1));
    int latent = 0;
    if (!encoder.empty() && !encoder.back()->output_shape.empty())
        latent = encoder.back()->output_shape.back();
    const double enc_end = p.column(0, "Encoder", encoder, lighten(palette::k_blue, 0.82), "Input",
                                    "image " + shape_text(input_shape), enc_params);
    p.column(ArchitecturePanel::box_w + ArchitecturePanel::column_gap, "Decoder", decoder,
             lighten(palette::k_green, 0.82), "Latent z = μ + σ ⊙ ε",
             "sample, " + (latent ? std::to_string(latent) : std::string("k")) + " values",
             dec_params);
    p.link(enc_end);
    FigureSpec f;
    f.title = "Network: " + thousands(enc_params + dec_params) + " parameters (encoder " +
              thousands(enc_params) + ", decoder " + thousands(dec_params) + ")";
    f.panels = {p.panel()};
    fit_figure(f);
    return f;
}

}  // namespace lm
