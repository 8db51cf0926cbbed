#pragma once
// Strict reading of a JSON object: every key is consumed or rejected, types and ranges are
// checked, and every error names the file and the key path ("scene.json: camera.fov").
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <set>
#include <string>

namespace conifer::scene {

// Parses JSON text; a syntax error (or a number such as 1e999) is an InputError naming the
// file, the line and the column: "a.json: invalid JSON: parse error at line 3, column 5: ...".
nlohmann::json parseJsonText(const std::string& text, const std::string& fileName);

class JsonReader {
public:
    JsonReader(const nlohmann::json& value, std::string file, std::string path);

    // Fails unless the value is an object; call done() when all keys were read.
    JsonReader object(const std::string& key) const;
    bool has(const std::string& key) const;
    void done() const; // rejects keys that were not read

    double number(const std::string& key, double fallback, double lo, double hi) const;
    int integer(const std::string& key, int fallback, int lo, int hi) const;
    bool boolean(const std::string& key, bool fallback) const;
    std::string string(const std::string& key, const std::string& fallback) const;
    glm::vec3 vec3(const std::string& key, glm::vec3 fallback, double lo, double hi) const;
    std::vector<JsonReader> array(const std::string& key) const; // array of objects
    const nlohmann::json& raw(const std::string& key) const;

    [[noreturn]] void fail(const std::string& key, const std::string& reason) const;
    std::string keyPath(const std::string& key) const;
    const std::string& file() const { return file_; }
    const nlohmann::json& value() const { return *value_; }

private:
    const nlohmann::json* lookup(const std::string& key) const;
    const nlohmann::json* value_;
    std::string file_;
    std::string path_;
    mutable std::set<std::string> read_;
};

} // namespace conifer::scene
