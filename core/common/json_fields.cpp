#include "core/common/json_fields.h"

#include <limits>

#include "core/common/error.h"

namespace lm {

namespace {

bool is_int(const nlohmann::json& v) {
    if (!v.is_number_integer()) return false;
    if (v.is_number_unsigned()) return v.get<std::uint64_t>() <= std::numeric_limits<int>::max();
    const auto i = v.get<std::int64_t>();
    return i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max();
}
bool is_number(const nlohmann::json& v) {
    return v.is_number();
}
bool is_boolean(const nlohmann::json& v) {
    return v.is_boolean();
}
bool is_string(const nlohmann::json& v) {
    return v.is_string();
}
bool is_object(const nlohmann::json& v) {
    return v.is_object();
}

}  // namespace

void throw_field_error(const std::string& where, const std::string& field, const std::string& what,
                       const nlohmann::json* found) {
    std::string text = "missing";
    if (found) {
        text = found->dump();
        if (text.size() > 40) text = text.substr(0, 37) + "...";
        text = "found " + text;
    }
    throw_input_error(where, "field '" + field + "': expected " + what + ", " + text);
}

JsonFields::JsonFields(const nlohmann::json& object, std::string where, std::string prefix,
                       const std::string& what)
    : object_(object), where_(std::move(where)), prefix_(std::move(prefix)) {
    if (!object_.is_object()) {
        if (prefix_.empty()) throw_input_error(where_, "expected " + what);
        throw_field_error(where_, prefix_.substr(0, prefix_.size() - 1), what, &object_);
    }
}

const nlohmann::json& JsonFields::required(const char* key, bool ok(const nlohmann::json&),
                                           const char* what) const {
    const auto it = object_.find(key);
    if (it == object_.end()) throw_field_error(where_, prefix_ + key, what, nullptr);
    if (!ok(*it)) throw_field_error(where_, prefix_ + key, what, &*it);
    return *it;
}

const nlohmann::json* JsonFields::optional(const char* key, bool ok(const nlohmann::json&),
                                           const char* what) const {
    const auto it = object_.find(key);
    if (it == object_.end() || it->is_null()) return nullptr;
    if (!ok(*it)) throw_field_error(where_, prefix_ + key, what, &*it);
    return &*it;
}

int JsonFields::integer(const char* key, const char* what) const {
    return required(key, is_int, what).get<int>();
}

double JsonFields::number(const char* key, const char* what) const {
    return required(key, is_number, what).get<double>();
}

std::string JsonFields::string(const char* key, const char* what) const {
    return required(key, is_string, what).get<std::string>();
}

JsonFields JsonFields::object(const char* key) const {
    return JsonFields(required(key, is_object, "a JSON object"), where_, prefix_ + key + ".");
}

int JsonFields::integer_or(const char* key, int fallback) const {
    const auto* v = optional(key, is_int, "an integer");
    return v ? v->get<int>() : fallback;
}

double JsonFields::number_or(const char* key, double fallback) const {
    const auto* v = optional(key, is_number, "a number");
    return v ? v->get<double>() : fallback;
}

bool JsonFields::boolean_or(const char* key, bool fallback) const {
    const auto* v = optional(key, is_boolean, "true or false");
    return v ? v->get<bool>() : fallback;
}

std::string JsonFields::string_or(const char* key, const std::string& fallback) const {
    const auto* v = optional(key, is_string, "a string");
    return v ? v->get<std::string>() : fallback;
}

bool JsonFields::has(const char* key) const {
    const auto it = object_.find(key);
    return it != object_.end() && !it->is_null();
}

}  // namespace lm
