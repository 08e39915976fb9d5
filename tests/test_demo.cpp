// The whole study, small: `demo --quick` end to end, again to check stage reuse, then with
// --vae-gan (the sharper-decoder study beside it).
#include <catch2/catch.hpp>

#include <filesystem>
#include <iterator>
#include <sstream>

#include "core/common/files.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("demo --quick runs the whole study and a second run reuses every stage", "[demo]") {
    test::TempDir dir("demo");
    const std::string out = (dir / "demo").string();
    auto first = test::run_cli("demo --quick --out '" + out + "'");
    INFO(first.output);
    REQUIRE(first.exit_code == 0);
    const auto index = std::filesystem::path(out) / "run/report/index.html";
    CHECK(std::filesystem::exists(index));
    // The report's path is the last line printed.
    std::string last = first.output;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    last = last.substr(last.rfind('\n') + 1);
    CHECK(last.find(index.string()) != std::string::npos);
    CHECK(std::filesystem::exists(std::filesystem::path(out) / "run/benchmark.json"));
    CHECK(std::filesystem::exists(std::filesystem::path(out) / "run/figures/loss.png"));

    auto second = test::run_cli("demo --quick --out '" + out + "'");
    INFO(second.output);
    REQUIRE(second.exit_code == 0);
    CHECK(second.output.find("up to date, reused") != std::string::npos);
    CHECK(second.output.find(": done in") == std::string::npos);  // no stage ran again

    // --vae-gan adds the sharper-decoder study and reruns nothing of the main one.
    auto third = test::run_cli("demo --quick --vae-gan --out '" + out + "'");
    INFO(third.output);
    REQUIRE(third.exit_code == 0);
    CHECK(third.output.find("] report: up to date, reused") != std::string::npos);
    // Every stage that ran is one of the study's, and both study runs planned all six plans.
    std::istringstream lines(third.output);
    int ran = 0;
    for (std::string line; std::getline(lines, line);)
        if (line.find(": done in") != std::string::npos) {
            ++ran;
            INFO(line);
            CHECK((line.find("dropout0:") != std::string::npos ||
                   line.find("vae-gan:") != std::string::npos ||
                   line.find("dropout0-case") != std::string::npos ||
                   line.find("vae-gan-case") != std::string::npos));
        }
    CHECK(ran == 2 * (3 + 6) + 1);  // train, benchmark, figures, six plans each; compare
    for (const char* run : {"run-dropout0", "run-vae-gan"}) {
        const auto plans = std::filesystem::path(out) / run / "plans";
        REQUIRE(std::filesystem::is_directory(plans));
        CHECK(std::distance(std::filesystem::directory_iterator(plans),
                            std::filesystem::directory_iterator()) == 6);
    }
    const auto page = std::filesystem::path(out) / "compare-vae-gan";
    CHECK(third.output.find("sharper-decoder comparison: " + (page / "index.html").string()) !=
          std::string::npos);
    CHECK(std::filesystem::exists(page / "reconstructions-compare.png"));
    const std::string html = read_file(page / "index.html");
    CHECK(html.find("case1 gd-length-feature: distinct_frames") != std::string::npos);
    CHECK(html.find("feature (discriminator)") != std::string::npos);
    const std::string summary = read_file(page / "summary.md");
    CHECK(summary.find("| vaegan.ssim | (absent) | (absent) | 30 |") != std::string::npos);
    CHECK(summary.find("| model.dropout | 0.5 | 0 | 0 |") != std::string::npos);
    // Every run's decoded planner is benchmarked in pixels and in its features, on one set of
    // plans: the comparison has the feature rows for all three runs.
    const auto feature_at = summary.find("| `spl/straight@feature` |");
    REQUIRE(feature_at != std::string::npos);
    const auto feature_row = summary.substr(feature_at);
    CHECK(feature_row.substr(0, feature_row.find('\n')).find("—") == std::string::npos);
    last = third.output;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    CHECK(last.substr(last.rfind('\n') + 1).find(index.string()) != std::string::npos);
}

TEST_CASE("demo rejects bad options with exit code 2", "[demo]") {
    CHECK(test::run_cli("demo --frames 5").exit_code == 2);
    CHECK(test::run_cli("demo --epochs 0").exit_code == 2);
}
