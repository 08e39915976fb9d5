// `latentmap encode`: frames → latent CSV (frame,mu_1..mu_k,logvar_1..logvar_k).
#include <iostream>

#include "core/common/error.h"
#include "core/data/dataset.h"
#include "core/data/run_folder.h"
#include "core/model/trainer.h"
#include "core/model/vae.h"
#include "report/cli/commands.h"

namespace lm::cli {

void add_encode_command(CLI::App& app) {
    auto* command =
        app.add_subcommand("encode", "Encode frames with a trained run's model into a latent CSV");
    struct Flags {
        std::string run, images, data, out;
    };
    auto flags = std::make_shared<Flags>();
    command->add_option("--run", flags->run, "Run folder with model.lmv")->required();
    auto* images =
        command->add_option("--images", flags->images, "Folder of PNG/JPEG images (natural order)");
    auto* data = command->add_option("--data", flags->data, "Data set folder (DATA/frames)");
    images->excludes(data);
    command->add_option("--out", flags->out, "CSV file to write")->required();
    command->callback([flags] {
        const Vae vae = load_vae(RunFolder{flags->run}.model_file());
        const auto& c = vae.config();
        if (c.channels != 3 || c.width != c.height)
            throw_input_error(flags->run, "encode reads RGB frames; this model has " +
                                              std::to_string(c.channels) + " channels");
        MatrixRf frames;
        if (!flags->data.empty()) {
            frames = load_dataset(flags->data, c.width).frames;
        } else if (!flags->images.empty()) {
            const auto files = list_image_files(flags->images);
            frames.resize(Eigen::Index(files.size()), vae.output_dim());
            for (std::size_t i = 0; i < files.size(); ++i) {
                const auto chw = to_chw(load_image(files[i], c.width, c.height));
                std::copy(chw.begin(), chw.end(), frames.row(Eigen::Index(i)).data());
            }
        } else {
            throw_input_error("encode", "give --images DIR or --data DATA");
        }
        write_latent_csv(flags->out, vae, frames);
        std::cout << "encoded " << frames.rows() << " frames into " << flags->out << std::endl;
    });
}

}  // namespace lm::cli
