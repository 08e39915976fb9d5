#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/image.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("natural order puts 2 before 10", "[common]") {
    std::vector<std::string> names = {"10.png",       "2.png",       "1.png",
                                      "frame-02.png", "frame-1.png", "a.png"};
    std::sort(names.begin(), names.end(), natural_less);
    CHECK(names == std::vector<std::string>{"1.png", "2.png", "10.png", "a.png", "frame-1.png",
                                            "frame-02.png"});
    CHECK(natural_less("000002.png", "000010.png"));
    CHECK_FALSE(natural_less("x10", "x9"));
}

TEST_CASE("atomic write replaces the file and leaves no temporary behind", "[common]") {
    test::TempDir dir("files");
    const auto target = dir / "sub/out.txt";
    write_file_atomic(target, "first");
    write_file_atomic(target, "second");
    CHECK(read_file(target) == "second");
    int entries = 0;
    for (auto& e : fs::directory_iterator(target.parent_path())) entries += e.is_regular_file();
    CHECK(entries == 1);
}

TEST_CASE("reading a missing or malformed file names it", "[common]") {
    test::TempDir dir("files");
    CHECK_THROWS_WITH(read_file(dir / "nope.json"),
                      Catch::Contains("nope.json") && Catch::Contains("no such file"));
    write_file_atomic(dir / "bad.json", "{\"a\": ");
    CHECK_THROWS_AS(read_json(dir / "bad.json"), InputError);
    CHECK_THROWS_WITH(read_json(dir / "bad.json"),
                      Catch::Contains("bad.json") && Catch::Contains("malformed JSON"));
    write_json_atomic(dir / "good.json", nlohmann::json{{"a", 1}});
    CHECK(read_json(dir / "good.json")["a"] == 1);
    // Found by fuzz_floorplan: a number beyond double's range is out_of_range, not a parse error.
    write_file_atomic(dir / "huge.json", "422222222011e12200019.4");
    CHECK_THROWS_WITH(read_json(dir / "huge.json"),
                      Catch::Contains("huge.json") && Catch::Contains("malformed JSON"));
}

TEST_CASE("SHA-256 and CRC-32 have their known answers", "[common]") {
    CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(crc32_of("123456789") == 0xCBF43926UL);
}

TEST_CASE("CHW conversion round trips", "[common]") {
    Image image(3, 2, 3);
    for (size_t i = 0; i < image.data.size(); ++i) image.data[i] = float(i) / 17.f;
    auto chw = to_chw(image);
    CHECK(chw[0] == image.at(0, 0, 0));
    CHECK(chw[6] == image.at(0, 0, 1));  // plane = 6
    Image back = from_chw(chw.data(), 3, 2, 3);
    CHECK(back.data == image.data);
    CHECK(to_float(to_8bit(image)).data.size() == image.data.size());
}

TEST_CASE("the CLI rejects bad usage with exit code 2", "[cli]") {
    auto none = test::run_cli("");
    CHECK(none.exit_code == 2);
    auto unknown = test::run_cli("no-such-command");
    CHECK(unknown.exit_code == 2);
    auto help = test::run_cli("--help");
    CHECK(help.exit_code == 0);
    CHECK_THAT(help.output, Catch::Contains("train"));
}
