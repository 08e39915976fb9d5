// Typed members of a JSON object read from a file: the one required-field reader of every
// JSON the project reads (model architecture, discriminator, config.json, training state).
// `where` names the object for errors: its file, optionally with the object's place in it
// ("RUN/model.lmv: architecture"); `prefix` goes before each key ("temporal.").
// Every failure is an InputError "<where>: field '<prefix><key>': expected <what>, found <v>"
// (or "..., missing" when there is no such member); nothing here aborts on user input.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace lm {

[[noreturn]] void throw_field_error(const std::string& where, const std::string& field,
                                    const std::string& what, const nlohmann::json* found);

class JsonFields {
  public:
    // requires: `object` outlives this. throws InputError "<where>: expected <what>" unless
    // object is a JSON object.
    JsonFields(const nlohmann::json& object, std::string where, std::string prefix = "",
               const std::string& what = "a JSON object");

    // Required members: present, not null, of the type; `what` is the expected value in words.
    int integer(const char* key, const char* what = "an integer") const;
    double number(const char* key, const char* what = "a number") const;
    std::string string(const char* key, const char* what = "a string") const;
    JsonFields object(const char* key) const;  // the member, with prefix "<prefix><key>."

    // Optional members: absent or null gives `fallback`; present with another type throws.
    int integer_or(const char* key, int fallback) const;
    double number_or(const char* key, double fallback) const;
    bool boolean_or(const char* key, bool fallback) const;
    std::string string_or(const char* key, const std::string& fallback) const;

    bool has(const char* key) const;  // present and not null
    const nlohmann::json& json() const { return object_; }

  private:
    const nlohmann::json& required(const char* key, bool ok(const nlohmann::json&),
                                   const char* what) const;
    const nlohmann::json* optional(const char* key, bool ok(const nlohmann::json&),
                                   const char* what) const;

    const nlohmann::json& object_;
    std::string where_, prefix_;
};

}  // namespace lm
