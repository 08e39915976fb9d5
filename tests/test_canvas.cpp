// The OSMesa canvas: exact fills, clipping, tiles, text, anti-aliasing.
#include <catch2/catch.hpp>

#include "render/gl/canvas.h"
#include "render/gl/font.h"

using namespace lm;

namespace {
Rgba pixel(const Image8& im, int x, int y) {
    return {im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2), 255};
}
}  // namespace

TEST_CASE("a canvas fill reads back exact colours", "[canvas]") {
    Canvas canvas(64, 48, {250, 250, 250, 255});
    canvas.fill_rect({8, 8, 20, 10}, {12, 200, 77, 255});
    canvas.fill_rect({40, 30, 10, 10}, palette::k_red);
    const Image8 im = canvas.finish();
    REQUIRE(im.width == 64);
    REQUIRE(im.height == 48);
    REQUIRE(im.channels == 3);
    CHECK(pixel(im, 0, 0) == Rgba{250, 250, 250, 255});
    CHECK(pixel(im, 8, 8) == Rgba{12, 200, 77, 255});  // top-left corner pixel, y down
    CHECK(pixel(im, 27, 17) == Rgba{12, 200, 77, 255});
    CHECK(pixel(im, 28, 17) == Rgba{250, 250, 250, 255});
    CHECK(pixel(im, 8, 18) == Rgba{250, 250, 250, 255});
    CHECK(pixel(im, 45, 35) == palette::k_red);
}

TEST_CASE("clipping, blending and anti-aliased edges", "[canvas]") {
    Canvas canvas(40, 40);
    canvas.push_clip({10, 10, 10, 10});
    canvas.fill_rect({0, 0, 40, 40}, palette::k_black);
    canvas.pop_clip();
    canvas.fill_rect({30, 0, 10, 10}, with_alpha(palette::k_black, 0.5));
    canvas.fill_circle({20, 30}, 6.3, palette::k_black);
    const Image8 im = canvas.finish();
    CHECK(pixel(im, 9, 9) == palette::k_white);
    CHECK(pixel(im, 10, 10) == palette::k_black);
    CHECK(pixel(im, 19, 19) == palette::k_black);
    CHECK(pixel(im, 20, 20) == palette::k_white);
    CHECK(std::abs(int(im.at(35, 5, 0)) - 128) <= 2);
    // The circle's rim has intermediate values: multisampling is on.
    int partial = 0;
    for (int y = 22; y < 38; ++y)
        for (int x = 12; x < 28; ++x)
            if (im.at(x, y, 0) > 20 && im.at(x, y, 0) < 235) ++partial;
    CHECK(partial > 6);
}

TEST_CASE("image tiles land on their pixels, nearest filter keeps values", "[canvas]") {
    Image8 tile(2, 2, 3);
    const std::uint8_t colours[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {10, 20, 30}};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) tile.at(i % 2, i / 2, c) = colours[i][c];
    Canvas canvas(20, 20);
    canvas.image({4, 4, 8, 8}, tile, Filter::nearest);
    const Image8 im = canvas.finish();
    CHECK(pixel(im, 4, 4) == Rgba{255, 0, 0, 255});
    CHECK(pixel(im, 11, 4) == Rgba{0, 255, 0, 255});
    CHECK(pixel(im, 4, 11) == Rgba{0, 0, 255, 255});
    CHECK(pixel(im, 11, 11) == Rgba{10, 20, 30, 255});
    CHECK(pixel(im, 3, 3) == palette::k_white);
}

TEST_CASE("text draws ink inside its measured box, rotated text runs vertically", "[canvas]") {
    Canvas canvas(200, 120);
    const TextStyle style{20, palette::k_black, HAlign::left, VAlign::top};
    const RectF box = canvas.text("Latent map", {10, 10}, style);
    const RectF vbox =
        canvas.text("axis", {150, 100}, {14, palette::k_black, HAlign::left, VAlign::bottom, true});
    const Image8 im = canvas.finish();
    int inside = 0, outside = 0;
    for (int y = 0; y < 60; ++y)
        for (int x = 0; x < 140; ++x) {
            if (im.at(x, y, 0) > 128) continue;
            const bool in =
                x >= box.x - 1 && x <= box.right() + 1 && y >= box.y - 1 && y <= box.bottom() + 1;
            (in ? inside : outside)++;
        }
    CHECK(inside > 50);
    CHECK(outside == 0);
    CHECK(vbox.h > vbox.w);
    int vertical_ink = 0;
    for (int y = int(vbox.y); y < int(vbox.bottom()); ++y)
        for (int x = int(vbox.x); x < int(vbox.right()); ++x) vertical_ink += im.at(x, y, 0) < 128;
    CHECK(vertical_ink > 20);
}

TEST_CASE("lines, dashes, polygons and arrows draw where asked", "[canvas]") {
    Canvas canvas(100, 60);
    canvas.line({10.5, 10.5}, {90.5, 10.5}, {palette::k_black, 1});
    canvas.line({10, 30}, {90, 30}, {palette::k_black, 3, {10, 10}});
    canvas.fill_polygon({{10, 40}, {40, 40}, {40, 45}, {15, 45}, {15, 55}, {10, 55}},
                        palette::k_blue);
    canvas.arrow({60, 50}, {90, 50}, {palette::k_red, 2});
    const Image8 im = canvas.finish();
    CHECK(pixel(im, 50, 10) == palette::k_black);  // a 1-px line on a pixel centre is exact
    CHECK(pixel(im, 50, 9) == palette::k_white);
    CHECK(im.at(15, 30, 0) < 40);                  // dash on
    CHECK(im.at(25, 30, 0) > 220);                 // gap
    CHECK(pixel(im, 12, 50) == palette::k_blue);   // inside the L
    CHECK(pixel(im, 30, 50) == palette::k_white);  // in its notch
    CHECK(im.at(84, 49, 1) < 150);                 // arrow head
}
