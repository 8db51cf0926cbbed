#include "scene/json_reader.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace conifer::scene {

namespace {
std::string show(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
} // namespace

nlohmann::json parseJsonText(const std::string& text, const std::string& fileName) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        // "[json.exception.parse_error.101] parse error at line 3, column 5: ..."; out_of_range
        // covers numbers such as 1e999.
        const std::string what = e.what();
        const auto at = what.find("] ");
        throw InputError(fileName, "invalid JSON: " + (at == std::string::npos ? what : what.substr(at + 2)));
    }
}

JsonReader::JsonReader(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value), file_(std::move(file)), path_(std::move(path)) {
    if (!value.is_object()) {
        throw InputError(file_ + (path_.empty() ? "" : ": " + path_),
                         std::string("expected an object, got ") + value.type_name());
    }
}

std::string JsonReader::keyPath(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
}

void JsonReader::fail(const std::string& key, const std::string& reason) const {
    throw InputError(file_ + ": " + keyPath(key), reason);
}

const nlohmann::json* JsonReader::lookup(const std::string& key) const {
    read_.insert(key);
    auto it = value_->find(key);
    return it == value_->end() ? nullptr : &*it;
}

bool JsonReader::has(const std::string& key) const { return value_->contains(key); }

JsonReader JsonReader::object(const std::string& key) const {
    const nlohmann::json* v = lookup(key);
    static const nlohmann::json empty = nlohmann::json::object();
    if (!v) return JsonReader(empty, file_, keyPath(key));
    if (!v->is_object()) fail(key, std::string("expected an object, got ") + v->type_name());
    return JsonReader(*v, file_, keyPath(key));
}

void JsonReader::done() const {
    for (auto it = value_->begin(); it != value_->end(); ++it) {
        if (!read_.count(it.key())) fail(it.key(), "unknown key");
    }
}

double JsonReader::number(const std::string& key, double fallback, double lo, double hi) const {
    const nlohmann::json* v = lookup(key);
    if (!v) return fallback;
    if (!v->is_number()) fail(key, std::string("expected a number, got ") + v->type_name());
    const double x = v->get<double>();
    if (!std::isfinite(x)) fail(key, "must be finite");
    if (x < lo || x > hi) fail(key, "must be in [" + show(lo) + ", " + show(hi) + "], got " + show(x));
    return x;
}

int JsonReader::integer(const std::string& key, int fallback, int lo, int hi) const {
    const nlohmann::json* v = lookup(key);
    if (!v) return fallback;
    if (!v->is_number_integer() && !(v->is_number_float() && std::floor(v->get<double>()) == v->get<double>())) {
        fail(key, std::string("expected an integer, got ") + (v->is_number() ? "a fraction" : v->type_name()));
    }
    const double x = v->get<double>();
    if (x < lo || x > hi) fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + show(x));
    return static_cast<int>(x);
}

bool JsonReader::boolean(const std::string& key, bool fallback) const {
    const nlohmann::json* v = lookup(key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(key, std::string("expected true or false, got ") + v->type_name());
    return v->get<bool>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback) const {
    const nlohmann::json* v = lookup(key);
    if (!v) return fallback;
    if (!v->is_string()) fail(key, std::string("expected a string, got ") + v->type_name());
    return v->get<std::string>();
}

glm::vec3 JsonReader::vec3(const std::string& key, glm::vec3 fallback, double lo, double hi) const {
    const nlohmann::json* v = lookup(key);
    if (!v) return fallback;
    if (!v->is_array() || v->size() != 3) fail(key, "expected an array of 3 numbers");
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) {
        const auto& e = (*v)[static_cast<size_t>(i)];
        if (!e.is_number()) fail(key + "[" + std::to_string(i) + "]", std::string("expected a number, got ") + e.type_name());
        const double x = e.get<double>();
        if (!std::isfinite(x)) fail(key + "[" + std::to_string(i) + "]", "must be finite");
        if (x < lo || x > hi) fail(key + "[" + std::to_string(i) + "]", "must be in [" + show(lo) + ", " + show(hi) + "], got " + show(x));
        out[i] = static_cast<float>(x);
    }
    return out;
}

std::vector<JsonReader> JsonReader::array(const std::string& key) const {
    const nlohmann::json* v = lookup(key);
    std::vector<JsonReader> out;
    if (!v) return out;
    if (!v->is_array()) fail(key, std::string("expected an array, got ") + v->type_name());
    for (size_t i = 0; i < v->size(); ++i) out.emplace_back((*v)[i], file_, keyPath(key) + "[" + std::to_string(i) + "]");
    return out;
}

const nlohmann::json& JsonReader::raw(const std::string& key) const {
    const nlohmann::json* v = lookup(key);
    static const nlohmann::json null;
    return v ? *v : null;
}

} // namespace conifer::scene
