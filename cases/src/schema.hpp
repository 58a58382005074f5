#pragma once
// The case-file schema: every key, its type, default, range and meaning. The one place defaults
// live. Keys whose default depends on other settings ("derived") are resolved in loader.cpp.
#include <string_view>
#include <vector>

namespace sph::schema {

enum class Type { Float, Int, Bool, String, FloatPair, FloatList, PointList, StringList };

struct KeySpec {
    std::string_view table; ///< "physics", or "fluid[]" for an array-of-tables entry
    std::string_view key;
    Type type;
    std::string_view default_toml; ///< TOML value text; empty = derived or optional
    std::string_view derived;      ///< how an empty default is found (empty = optional)
    double lo = -1e300, hi = 1e300;
    bool lo_open = false, hi_open = false;
    std::vector<std::string_view> choices; ///< allowed strings (String and StringList keys)
    std::string_view unit;
    std::string_view help;
};

const std::vector<KeySpec>& keys();
const KeySpec* find(std::string_view table, std::string_view key);
bool isTable(std::string_view table);      ///< a plain [table]
bool isArrayTable(std::string_view table); ///< an [[array of tables]]
std::vector<std::string_view> tableNames();
std::string_view typeName(Type t);

} // namespace sph::schema
