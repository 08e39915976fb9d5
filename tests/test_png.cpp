#include <catch2/catch.hpp>

#include <GL/gl.h>

#include "core/common/error.h"
#include "core/common/files.h"
#include "render/gl/context.h"
#include "render/gl/png.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("PNG round trip keeps pixels and text chunks", "[png]") {
    test::TempDir dir("png");
    for (int channels : {1, 3, 4}) {
        Image8 image(7, 5, channels);
        for (size_t i = 0; i < image.data.size(); ++i)
            image.data[i] = static_cast<std::uint8_t>(i * 37 % 256);
        PngOptions options;
        options.text = {{"run", "demo"}, {"figure", "loss"}, {"revision", "abc123"}};
        write_png(dir / "a.png", image, options);
        PngFile back = read_png(dir / "a.png");
        CHECK(back.image.width == 7);
        CHECK(back.image.height == 5);
        CHECK(back.image.channels == channels);
        CHECK(back.image.data == image.data);
        CHECK(back.text == options.text);
    }
}

TEST_CASE("damaged PNG files are rejected with the path", "[png]") {
    test::TempDir dir("png");
    Image8 image(16, 16, 3, 200);
    const std::string bytes = encode_png(image);
    write_file_atomic(dir / "truncated.png", bytes.substr(0, bytes.size() / 2));
    CHECK_THROWS_WITH(read_png(dir / "truncated.png"), Catch::Contains("truncated.png"));
    write_file_atomic(dir / "text.png", "hello, not a png");
    CHECK_THROWS_WITH(read_png(dir / "text.png"), Catch::Contains("not a PNG"));
}

TEST_CASE("an OSMesa context clears to an exact colour", "[gl]") {
    GlContext context(32, 16);
    glClearColor(1.f, 0.5f, 0.f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
    Image8 pixels = context.read_pixels();
    REQUIRE(pixels.width == 32);
    CHECK(int(pixels.at(0, 0, 0)) == 255);
    CHECK(std::abs(int(pixels.at(31, 15, 1)) - 128) <= 1);
    CHECK(int(pixels.at(5, 5, 2)) == 0);
}
