// `latentmap ablation --out FILE HOUSE=THESIS_RUN,TEMPORAL_RUN ...`: the navigation ablation
// table (report/ablation.h) from the runs' benchmark.json, written atomically to FILE (the
// demo writes RUN/ablation.json, which `figures` and `report` show).
#include <cstdio>

#include "core/common/error.h"
#include "core/common/files.h"
#include "report/ablation.h"
#include "report/cli/commands.h"
#include "report/cli/nav_run.h"

namespace lm::cli {

void add_ablation_command(CLI::App& app) {
    struct Flags {
        std::string out;
        std::vector<std::string> sources;
    };
    auto flags = std::make_shared<Flags>();
    auto* command = app.add_subcommand("ablation",
                                       "The navigation ablation (thesis VAE, + verified shortcuts, "
                                       "+ temporal term, both) per house");
    command->add_option("--out", flags->out, "JSON file to write, e.g. RUN/ablation.json")
        ->required();
    command->add_option("sources", flags->sources, "HOUSE=THESIS_RUN,TEMPORAL_RUN, one per house")
        ->required();
    command->callback([flags] {
        std::vector<AblationSource> sources;
        for (const auto& text : flags->sources)
            sources.push_back(parse_ablation_source("sources", text));
        const nlohmann::json table = build_ablation(sources);
        write_json_atomic(flags->out, table);
        for (const auto& house : table["houses"]) {
            std::printf("%s (%s pairs, %s shortcut pairs)\n",
                        house["house"].get<std::string>().c_str(),
                        number_or_dash(house["pairs"], "%.0f").c_str(),
                        number_or_dash(house["shortcut_pairs"], "%.0f").c_str());
            std::printf("  %-22s %8s %6s %10s %10s %10s %12s\n", "", "success", "SPL", "SPL short",
                        "precision", "localised", "novel succ.");
            for (const auto& r : house["rows"])
                std::printf("  %-22s %8s %6s %10s %10s %10s %12s\n",
                            r["row"].get<std::string>().c_str(),
                            number_or_dash(r["success"], "%.1f%%", 100).c_str(),
                            number_or_dash(r["spl"], "%.3f").c_str(),
                            number_or_dash(r["spl_shortcut"], "%.3f").c_str(),
                            number_or_dash(r["shortcut_precision"], "%.1f%%", 100).c_str(),
                            number_or_dash(r["localisation"], "%.1f%%", 100).c_str(),
                            number_or_dash(r["novel_success"], "%.1f%%", 100).c_str());
        }
        std::printf("-> %s\n", flags->out.c_str());
    });
}

}  // namespace lm::cli
