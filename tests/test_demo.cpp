// The whole study, small: `demo --quick` end to end, then again to check stage reuse.
#include <catch2/catch.hpp>

#include <filesystem>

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
}

TEST_CASE("demo rejects bad options with exit code 2", "[demo]") {
    CHECK(test::run_cli("demo --frames 5").exit_code == 2);
    CHECK(test::run_cli("demo --epochs 0").exit_code == 2);
}
