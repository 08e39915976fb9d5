// The one required-field JSON reader (core/common/json_fields.h) and the readers built on it:
// every wrong or missing field is an InputError naming the file, the field and what was expected.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/json_fields.h"
#include "core/model/discriminator.h"
#include "core/model/temporal.h"
#include "core/model/vae.h"
#include "core/model/vaegan.h"

using namespace lm;
using Catch::Matchers::Contains;
using nlohmann::json;

TEST_CASE("json fields: required and optional members by type", "[common][json]") {
    const json j = {{"n", 3},          {"x", 1.5},     {"s", "text"},
                    {"o", {{"m", 2}}}, {"z", nullptr}, {"b", true}};
    const JsonFields f(j, "f.json");
    CHECK(f.integer("n") == 3);
    CHECK(f.number("x") == 1.5);
    CHECK(f.number("n") == 3.0);  // an integer is a number
    CHECK(f.string("s") == "text");
    CHECK(f.object("o").integer("m") == 2);
    CHECK(f.integer_or("absent", 7) == 7);
    CHECK(f.integer_or("z", 7) == 7);  // null reads as absent
    CHECK(f.number_or("x", 0) == 1.5);
    CHECK(f.string_or("absent", "d") == "d");
    CHECK(f.boolean_or("b", false));
    CHECK_FALSE(f.boolean_or("absent", false));
    CHECK(f.has("n"));
    CHECK_FALSE(f.has("z"));

    CHECK_THROWS_WITH(f.integer("x"), "f.json: field 'x': expected an integer, found 1.5");
    CHECK_THROWS_WITH(f.integer("absent"), "f.json: field 'absent': expected an integer, missing");
    CHECK_THROWS_WITH(f.number("s", "a weight"),
                      "f.json: field 's': expected a weight, found \"text\"");
    CHECK_THROWS_WITH(f.object("o").string("m"), "f.json: field 'o.m': expected a string, found 2");
    CHECK_THROWS_WITH(f.object("n"), "f.json: field 'n': expected a JSON object, found 3");
    CHECK_THROWS_WITH(f.integer_or("s", 1), Contains("field 's': expected an integer"));
    CHECK_THROWS_WITH(f.boolean_or("n", false),
                      "f.json: field 'n': expected true or false, found 3");
    CHECK_THROWS_WITH(JsonFields(json::array(), "a.json"), "a.json: expected a JSON object");
    const json big = {{"n", 1LL << 40}};
    CHECK_THROWS_AS(JsonFields(big, "b.json").integer("n"), InputError);
}

TEST_CASE("json fields: model, discriminator, temporal and vae-gan readers name the field",
          "[common][json][model]") {
    json vae = to_json(VaeConfig{});
    CHECK(vae_config_from_json(vae, "m.lmv: architecture").latent == VaeConfig{}.latent);
    vae["latent"] = "four";
    CHECK_THROWS_WITH(vae_config_from_json(vae, "m.lmv: architecture"),
                      "m.lmv: architecture: field 'latent': expected an integer, found \"four\"");
    vae.erase("dropout");
    vae["latent"] = 4;
    CHECK_THROWS_WITH(vae_config_from_json(vae, "m.lmv: architecture"),
                      Contains("field 'dropout': expected a number in [0,1), missing"));

    const json dis = {{"width", 60}, {"height", 60}, {"channels", 3}, {"filters", 1.5}};
    CHECK_THROWS_WITH(discriminator_config_from_json(dis, "m.lmv: discriminator"),
                      Contains("m.lmv: discriminator: field 'filters': expected an integer"));

    CHECK(temporal_from_json(nullptr, "t").weight == 0);  // older checkpoints: off
    CHECK(temporal_from_json({{"weight", 2}}, "t").window == TemporalOptions{}.window);
    CHECK_THROWS_WITH(temporal_from_json({{"window", "3"}}, "m.lmv: temporal"),
                      "m.lmv: temporal: field 'window': expected an integer, found \"3\"");
    CHECK(vaegan_from_json({{"gamma", 0.5}}, "v").gamma == 0.5);
    CHECK_THROWS_WITH(vaegan_from_json({{"filters", true}}, "v"),
                      "v: field 'filters': expected an integer, found true");
}
