// `latentmap decode`: latent points → PNG images (decoded_001.png, …).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/common/error.h"
#include "core/common/image.h"
#include "core/data/run_folder.h"
#include "core/model/vae.h"
#include "render/gl/png.h"
#include "report/cli/commands.h"

namespace lm::cli {

namespace {

std::vector<float> parse_point(const std::string& text, int dims) {
    std::vector<float> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
        if (used == 0 || used != item.size() || !std::isfinite(v))
            throw_input_error("--z \"" + text + "\"", "\"" + item + "\" is not a finite number");
        out.push_back(float(v));
    }
    if (int(out.size()) != dims)
        throw_input_error("--z \"" + text + "\"", "expected " + std::to_string(dims) +
                                                      " comma-separated numbers, got " +
                                                      std::to_string(out.size()));
    return out;
}

}  // namespace

void add_decode_command(CLI::App& app) {
    auto* command = app.add_subcommand(
        "decode", "Decode latent points with a trained run's model into PNG images");
    struct Flags {
        std::string run, out;
        std::vector<std::string> points;
    };
    auto flags = std::make_shared<Flags>();
    command->add_option("--run", flags->run, "Run folder with model.lmv")->required();
    command->add_option("--z", flags->points, "A latent point \"a,b,c,d\" (repeat for more)")
        ->required();
    command->add_option("--out", flags->out, "Folder for decoded_001.png, …")->required();
    command->callback([flags] {
        const Vae vae = load_vae(RunFolder{flags->run}.model_file());
        const auto& c = vae.config();
        MatrixRf z(Eigen::Index(flags->points.size()), vae.latent_dim());
        for (std::size_t i = 0; i < flags->points.size(); ++i) {
            const auto p = parse_point(flags->points[i], vae.latent_dim());
            for (int j = 0; j < vae.latent_dim(); ++j) z(Eigen::Index(i), j) = p[std::size_t(j)];
        }
        const MatrixRf images = vae.decode(z);
        for (Eigen::Index i = 0; i < images.rows(); ++i) {
            const Image8 image =
                to_8bit(from_chw(images.row(i).data(), c.width, c.height, c.channels));
            char name[32];
            std::snprintf(name, sizeof(name), "decoded_%03d.png", int(i + 1));
            PngOptions options;
            options.text["latentmap-z"] = flags->points[std::size_t(i)];
            options.text["latentmap-run"] = flags->run;
            write_png(std::filesystem::path(flags->out) / name, image, options);
        }
        std::cout << "decoded " << images.rows() << " images into " << flags->out << std::endl;
    });
}

}  // namespace lm::cli
