// Case loading: TOML text -> checked document (keys, types) -> overrides -> effective settings
// (defaults, derived defaults, ranges) -> Scene (geometry built into particles).
#include "geometry.hpp"
#include "schema.hpp"
#include "sph/error.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/physics.hpp"
#include "sph/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>

namespace sph {
namespace {

using schema::KeySpec;
using schema::Type;

std::size_t editDistance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min(
                {prev[j] + 1, cur[j - 1] + 1,
                 prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string nearest(std::string_view word, const std::vector<std::string_view>& candidates) {
    std::string best;
    std::size_t best_d = SIZE_MAX;
    for (auto c : candidates) {
        const std::size_t d = editDistance(word, c);
        if (d < best_d) {
            best_d = d;
            best = std::string(c);
        }
    }
    if (best_d > std::max<std::size_t>(2, word.size() / 2))
        return {};
    return best;
}

std::vector<std::string_view> keysOf(std::string_view table) {
    std::vector<std::string_view> out;
    for (const auto& k : schema::keys())
        if (k.table == table)
            out.push_back(k.key);
    return out;
}

std::string join(const std::vector<std::string_view>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i)
        s += (i ? ", " : "") + std::string(v[i]);
    return s;
}

/// Where a value came from, for messages: "cases/x.toml:12" or "--set physics.alpha=0.05".
class Origins {
public:
    explicit Origins(std::string file) : file_(std::move(file)) {}
    std::string at(const toml::node& n) const {
        auto it = overridden_.find(&n);
        if (it != overridden_.end())
            return it->second;
        if (n.source().begin.line)
            return fmt::format("{}:{}", file_, n.source().begin.line);
        return file_;
    }
    void mark(const toml::node* n, std::string what) { overridden_[n] = std::move(what); }
    const std::string& file() const { return file_; }

private:
    std::string file_;
    std::map<const toml::node*, std::string> overridden_;
};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
    throw InputError(where + ": " + what);
}

std::string qualified(std::string_view table, std::string_view key) {
    return std::string(table) + "." + std::string(key);
}

/// A number the loader can read as a double: a float, or an integer a double holds exactly
/// (toml++ converts no integer beyond 2^53, so reading one would fail later, as an internal error).
bool isNumber(const toml::node& n) {
    return n.is_floating_point() || (n.is_integer() && n.value<double>().has_value());
}

void checkType(const toml::node& n, const KeySpec& spec, const std::string& name,
               const Origins& o) {
    bool ok = false;
    switch (spec.type) {
    case Type::Float:
        ok = isNumber(n);
        break;
    case Type::Int:
        ok = n.is_integer();
        break;
    case Type::Bool:
        ok = n.is_boolean();
        break;
    case Type::String:
        ok = n.is_string();
        break;
    case Type::FloatPair:
    case Type::FloatList: {
        const auto* a = n.as_array();
        ok =
            a && std::all_of(a->begin(), a->end(), [](const toml::node& e) { return isNumber(e); });
        if (ok && spec.type == Type::FloatPair)
            ok = a->size() == 2;
        break;
    }
    case Type::StringList: {
        const auto* a = n.as_array();
        ok = a &&
             std::all_of(a->begin(), a->end(), [](const toml::node& e) { return e.is_string(); });
        break;
    }
    case Type::PointList: {
        const auto* a = n.as_array();
        ok = a && std::all_of(a->begin(), a->end(), [](const toml::node& e) {
                 const auto* p = e.as_array();
                 return p && p->size() == 2 && isNumber((*p)[0]) && isNumber((*p)[1]);
             });
        break;
    }
    }
    if (!ok)
        fail(o.at(n), fmt::format("key '{}' must be {}{}", name, schema::typeName(spec.type),
                                  n.is_integer() && !isNumber(n)
                                      ? " (an integer beyond 2^53 is not exact as a number: "
                                        "write it as a float, e.g. 1e17)"
                                      : ""));
}

/// The range rule of a key as text ("> 0 and <= 1 (m)"), for messages.
std::string rangeText(const KeySpec& spec) {
    std::string range;
    if (spec.lo > -1e299)
        range += fmt::format("{} {}", spec.lo_open ? ">" : ">=", spec.lo);
    if (spec.hi < 1e299)
        range += fmt::format("{}{} {}", range.empty() ? "" : " and ",
                             spec.hi_open ? "<" : "<=", spec.hi);
    return range + (spec.unit.empty() ? "" : fmt::format(" ({})", spec.unit));
}

/// Throws the out-of-range error for `name` = v (at `where`) when v breaks the key's range.
void checkValueRange(double v, const KeySpec& spec, const std::string& name,
                     const std::string& where) {
    const bool lo_bad = spec.lo_open ? !(v > spec.lo) : !(v >= spec.lo);
    const bool hi_bad = spec.hi_open ? !(v < spec.hi) : !(v <= spec.hi);
    if (lo_bad || hi_bad || !std::isfinite(v))
        fail(where,
             fmt::format("{} = {} is out of range: it must be {}", name, v, rangeText(spec)));
}

/// Range check of a numeric entry (or of each number in a list) of an [[array]] table.
void checkEntryRange(const toml::node& n, const KeySpec& spec, const std::string& name,
                     const Origins& o) {
    auto check = [&](const toml::node& e) {
        checkValueRange(e.value<double>().value(), spec, name, o.at(n));
    };
    if (n.is_floating_point() || n.is_integer())
        check(n);
    else if (const auto* a = n.as_array())
        for (const auto& e : *a) {
            if (e.is_floating_point() || e.is_integer())
                check(e);
            else if (const auto* p = e.as_array())
                for (const auto& q : *p)
                    check(q);
        }
}

void checkUnknownKeys(const toml::table& tbl, std::string_view schema_table,
                      const std::string& prefix, const Origins& o) {
    const auto valid = keysOf(schema_table);
    for (auto&& [k, v] : tbl) {
        const std::string_view key = k.str();
        const KeySpec* spec = schema::find(schema_table, key);
        if (!spec) {
            const std::string near = nearest(key, valid);
            fail(o.at(v),
                 fmt::format("unknown key '{}{}'{}; valid keys in [{}]: {}", prefix, key,
                             near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                             prefix.substr(0, prefix.size() - 1), join(valid)));
        }
        checkType(v, *spec, prefix + std::string(key), o);
        if (schema_table.ends_with("[]"))
            checkEntryRange(v, *spec, prefix + std::string(key), o);
    }
}

void checkDocument(const toml::table& doc, const Origins& o) {
    std::vector<std::string_view> tables;
    for (auto t : schema::tableNames())
        tables.push_back(t.ends_with("[]") ? t.substr(0, t.size() - 2) : t);
    for (auto&& [k, v] : doc) {
        const std::string name(k.str());
        if (schema::isTable(name)) {
            if (!v.is_table())
                fail(o.at(v), fmt::format("'{}' must be a table ([{}])", name, name));
            checkUnknownKeys(*v.as_table(), name, name + ".", o);
        } else if (schema::isArrayTable(name)) {
            const auto* arr = v.as_array();
            if (!arr || !arr->is_array_of_tables())
                fail(o.at(v), fmt::format("'{}' must be an array of tables ([[{}]])", name, name));
            for (std::size_t i = 0; i < arr->size(); ++i)
                checkUnknownKeys(*(*arr)[i].as_table(), name + "[]", fmt::format("{}.{}.", name, i),
                                 o);
        } else {
            const std::string near = nearest(name, tables);
            fail(o.at(v),
                 fmt::format("unknown table or key '{}'{}; valid tables: {}", name,
                             near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                             join(tables)));
        }
    }
}

toml::table parseToml(const std::string& text, const std::string& origin) {
    try {
        return toml::parse(text, origin);
    } catch (const toml::parse_error& e) {
        throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin,
                                     e.source().begin.line, e.source().begin.column,
                                     e.description()));
    }
}

/// Inserts `value` (a node) at `key` in `tbl`, replacing what was there.
void assign(toml::table& tbl, std::string_view key, const toml::node& value) {
    value.visit([&](const auto& n) { tbl.insert_or_assign(key, n); });
}

void applyOverride(toml::table& doc, const Override& ov, Origins& o,
                   std::vector<toml::table>& keep) {
    const std::string where = fmt::format("--set {}={}", ov.key, ov.value);
    std::vector<std::string> parts;
    std::stringstream ss(ov.key);
    for (std::string p; std::getline(ss, p, '.');)
        parts.push_back(p);
    std::vector<std::string_view> tables;
    for (auto t : schema::tableNames())
        tables.push_back(t.ends_with("[]") ? t.substr(0, t.size() - 2) : t);
    if (parts.size() < 2)
        fail(where, fmt::format("'{}' is not a dotted key like physics.alpha", ov.key));
    const std::string& table = parts[0];
    toml::table* target = nullptr;
    std::string schema_table, key;
    if (schema::isTable(table) && parts.size() == 2) {
        if (!doc.contains(table))
            doc.insert(table, toml::table{});
        target = doc[table].as_table();
        schema_table = table;
        key = parts[1];
    } else if (schema::isArrayTable(table) && parts.size() == 3) {
        auto* arr = doc[table].as_array();
        char* end = nullptr;
        const long idx = std::strtol(parts[1].c_str(), &end, 10);
        if (!arr || *end || idx < 0 || static_cast<std::size_t>(idx) >= arr->size())
            fail(where, fmt::format("'{}.{}' does not exist: the case has {} [[{}]] entries "
                                    "(indices from 0)",
                                    table, parts[1], arr ? arr->size() : 0, table));
        target = (*arr)[static_cast<std::size_t>(idx)].as_table();
        schema_table = table + "[]";
        key = parts[2];
    } else {
        const std::string near = nearest(table, tables);
        fail(where,
             fmt::format("unknown key '{}'{}; keys look like table.key (physics.alpha) or "
                         "fluid.0.max for [[array]] entries",
                         ov.key,
                         near.empty() ? "" : fmt::format(" (did you mean table '{}'?)", near)));
    }
    const KeySpec* spec = schema::find(schema_table, key);
    if (!spec) {
        const std::string near = nearest(key, keysOf(schema_table));
        fail(where,
             fmt::format("unknown key '{}'{}; valid keys in [{}]: {}", ov.key,
                         near.empty() ? "" : fmt::format(" (did you mean '{}.{}'?)", table, near),
                         table, join(keysOf(schema_table))));
    }
    // Bare words are strings, so --set render.colormap=grey works without quotes.
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + ov.value);
    } catch (const toml::parse_error&) {
        if (spec->type != Type::String)
            fail(where, fmt::format("value '{}' is not valid: key '{}' must be {}", ov.value,
                                    ov.key, schema::typeName(spec->type)));
        parsed = toml::table{};
        parsed.insert("v", ov.value);
    }
    keep.push_back(std::move(parsed));
    const toml::node& value = *keep.back().get("v");
    checkType(value, *spec, ov.key, Origins(where));
    assign(*target, key, value);
    o.mark(target->get(key), where);
}

/// Effective settings: document values over defaults, with the origin of each for messages.
class Settings {
public:
    Settings(toml::table& doc, Origins& o) : doc_(doc), o_(o) {}

    const toml::node* user(std::string_view table, std::string_view key) const {
        const auto* t = doc_.get_as<toml::table>(table);
        return t ? t->get(key) : nullptr;
    }
    bool has(std::string_view table, std::string_view key) const { return user(table, key); }

    /// The node for a key: the user's or the default's.
    const toml::node& node(std::string_view table, std::string_view key) {
        if (const toml::node* n = user(table, key))
            return *n;
        const KeySpec* spec = schema::find(table, key);
        if (!spec || spec->default_toml.empty())
            throw Error(fmt::format("internal: no value for {}.{}", table, key));
        auto& t = defaults_[qualified(table, key)];
        if (t.empty())
            t = toml::parse("v = " + std::string(spec->default_toml));
        return *t.get("v");
    }
    std::string where(std::string_view table, std::string_view key) const {
        const toml::node* n = user(table, key);
        return n ? o_.at(*n) : fmt::format("{} (default of {}.{})", o_.file(), table, key);
    }

    double num(std::string_view table, std::string_view key) {
        const double v = node(table, key).value<double>().value();
        checkRange(table, key, v);
        return v;
    }
    int integer(std::string_view table, std::string_view key) {
        const auto v = node(table, key).value<std::int64_t>().value();
        checkRange(table, key, static_cast<double>(v));
        return static_cast<int>(v);
    }
    bool boolean(std::string_view table, std::string_view key) {
        return node(table, key).value<bool>().value();
    }
    std::string str(std::string_view table, std::string_view key) {
        std::string v = node(table, key).value<std::string>().value();
        const KeySpec* spec = schema::find(table, key);
        if (!spec->choices.empty() &&
            std::find(spec->choices.begin(), spec->choices.end(), v) == spec->choices.end()) {
            const std::string near = nearest(v, spec->choices);
            fail(where(table, key),
                 fmt::format("{}.{} = \"{}\" is not allowed; allowed values: {}{}", table, key, v,
                             join(spec->choices),
                             near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near)));
        }
        return v;
    }
    std::vector<double> list(std::string_view table, std::string_view key) {
        std::vector<double> out;
        for (const auto& e : *node(table, key).as_array()) {
            out.push_back(e.value<double>().value());
            checkRange(table, key, out.back());
        }
        return out;
    }
    /// A list of strings, each one of the key's choices.
    std::vector<std::string> strings(std::string_view table, std::string_view key) {
        std::vector<std::string> out;
        const KeySpec* spec = schema::find(table, key);
        for (const auto& e : *node(table, key).as_array()) {
            std::string v = e.value<std::string>().value();
            if (!spec->choices.empty() &&
                std::find(spec->choices.begin(), spec->choices.end(), v) == spec->choices.end()) {
                const std::string near = nearest(v, spec->choices);
                fail(where(table, key),
                     fmt::format("{}.{} lists \"{}\", which is not allowed; allowed values: {}{}",
                                 table, key, v, join(spec->choices),
                                 near.empty() ? "" : fmt::format(" (did you mean \"{}\"?)", near)));
            }
            if (std::find(out.begin(), out.end(), v) == out.end())
                out.push_back(v);
        }
        return out;
    }
    /// Sets a derived value, so the effective settings show it.
    void derive(std::string_view table, std::string_view key, const toml::node& value) {
        if (!doc_.contains(table))
            doc_.insert(table, toml::table{});
        assign(*doc_[table].as_table(), key, value);
    }
    void checkRange(std::string_view table, std::string_view key, double v) const {
        checkValueRange(v, *schema::find(table, key), qualified(table, key), where(table, key));
    }
    /// Every scalar table with defaults filled in (for run.json and reproducibility).
    toml::table effective() {
        toml::table out;
        for (const auto& k : schema::keys()) {
            if (k.table.ends_with("[]"))
                continue;
            if (!out.contains(k.table))
                out.insert(k.table, toml::table{});
            if (has(k.table, k.key) || !k.default_toml.empty())
                assign(*out[k.table].as_table(), k.key, node(k.table, k.key));
        }
        for (auto&& [k, v] : doc_)
            if (v.is_array())
                assign(out, k.str(), v);
        return out;
    }

private:
    toml::table& doc_;
    Origins& o_;
    std::map<std::string, toml::table> defaults_;
};

/// Largest particle count a case may build (fluid or boundary), and largest number of output
/// events: beyond these a case would exhaust memory before it could fail politely.
constexpr double kMaxParticles = 2e7;
constexpr double kMaxEvents = 1e6;

/// Hydrostatic densities of a block's rows standing at heights `rows` (the surface half a row
/// spacing above the top row).
std::vector<double> rowDensities(const std::vector<double>& rows, double dx,
                                 const PhysicsParams& ph) {
    std::vector<double> rho(rows.size());
    if (rows.empty())
        return rho;
    const double surface = rows.back() + 0.5 * dx;
    for (std::size_t j = 0; j < rows.size(); ++j)
        rho[j] = densityFromPressure(ph.rho0 * ph.gravity * (surface - rows[j]), ph);
    return rho;
}

/// Heights of a block's rows, compressed to their hydrostatic density: with every particle's
/// mass rho0 dx^2, row j spans dx rho0 / rho_j, so that the particles' volumes m / rho tile the
/// block. On an even lattice with hydrostatic densities the volumes are smaller than the
/// lattice's cells (by g depth / c0^2, 1 % at the bottom of a column with c0 = 10 sqrt(g H)),
/// the SPH pressure gradient comes out that much too small, and a column at rest settles with
/// its pressure about 2 % high at every resolution (measured in the 0.5 m tank: +1.9 % at
/// dx = 0.02 and 0.01 m, +0.8 % with c0 doubled). The bottom row stays half a spacing above the
/// block's floor, one boundary-force range r0 from the wall's particles.
std::vector<double> compressedRows(double y0, std::size_t ny, double dx, const PhysicsParams& ph) {
    std::vector<double> rows(ny);
    for (std::size_t j = 0; j < ny; ++j)
        rows[j] = y0 + (double(j) + 0.5) * dx;
    if (ny == 0 || !(ph.gravity > 0))
        return rows;
    for (int pass = 0; pass < 3; ++pass) { // the densities depend on the compressed surface
        const std::vector<double> rho = rowDensities(rows, dx, ph);
        for (std::size_t j = 1; j < ny; ++j)
            rows[j] = rows[j - 1] + 0.5 * dx * (ph.rho0 / rho[j - 1] + ph.rho0 / rho[j]);
    }
    return rows;
}

/// Boundary particles a polyline (or, `closed`, a polygon's outline; `filled`, also its inside)
/// would get at `spacing`.
double expectedBoundaryCount(const std::vector<geometry::Vec2>& pts, double spacing, bool closed,
                             bool filled) {
    double n = 1, xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (i + 1 < pts.size() || closed) {
            const auto& a = pts[i];
            const auto& b = pts[(i + 1) % pts.size()];
            n += std::hypot(b.x - a.x, b.y - a.y) / spacing + 1;
        }
        xmin = std::min(xmin, pts[i].x);
        xmax = std::max(xmax, pts[i].x);
        ymin = std::min(ymin, pts[i].y);
        ymax = std::max(ymax, pts[i].y);
    }
    if (filled)
        n += ((xmax - xmin) / spacing + 2) * ((ymax - ymin) / spacing + 2);
    return n;
}

std::vector<geometry::Vec2> points(const toml::node& n) {
    std::vector<geometry::Vec2> out;
    for (const auto& e : *n.as_array()) {
        const auto& p = *e.as_array();
        out.push_back({p[0].value<double>().value(), p[1].value<double>().value()});
    }
    return out;
}

std::array<double, 2> pair(const toml::node& n) {
    const auto& a = *n.as_array();
    return {a[0].value<double>().value(), a[1].value<double>().value()};
}

/// case.name names the default output directory out/<name>: a plain file name only, so that it
/// can never point outside out/ (no separator, no "." or "..", no control characters).
void checkCaseName(const std::string& name, const std::string& where) {
    constexpr std::size_t kMaxName = 128;
    const bool control = std::any_of(name.begin(), name.end(),
                                     [](char c) { return static_cast<unsigned char>(c) < 0x20; });
    if (name.empty() || name == "." || name == ".." || name.size() > kMaxName || control ||
        name.find_first_of("/\\") != std::string::npos)
        fail(where, fmt::format("case.name = \"{}\" is not a plain file name (it names the default "
                                "output directory out/<name>): use letters, digits, '_', '-' or "
                                "'.', at most {} characters, no '/' and not '.' or '..'; to write "
                                "elsewhere, give -o DIR",
                                name, kMaxName));
}

Scene build(toml::table doc, Origins& o, const std::string& default_name) {
    checkDocument(doc, o);
    Settings s(doc, o);
    Scene sc;

    sc.name = s.has("case", "name") ? s.str("case", "name") : default_name;
    checkCaseName(sc.name, s.where("case", "name"));
    sc.title = s.str("case", "title");
    sc.reference = s.str("case", "reference");
    sc.reference_particles = s.integer("case", "reference_particles");
    sc.reference_boundary = s.integer("case", "reference_boundary");

    SolverConfig& cfg = sc.solver;
    cfg.dx = s.num("particles", "dx");
    cfg.h_factor = s.num("particles", "h_factor");
    // physics.model = "tang_mao_2001": the paper's model as published. Every term beyond it
    // defaults to off and the walls to the paper's: boundary particles one fluid spacing apart
    // (its particle counts), in eq. (7) only. A key the case or a --set gives still wins.
    const bool paper_model = s.str("physics", "model") == "tang_mao_2001";
    if (paper_model) {
        for (const char* key : {"alpha", "beta", "delta", "xsph"})
            if (!s.has("physics", key))
                s.derive("physics", key, toml::value<double>(0.0));
        if (!s.has("physics", "shepard_interval"))
            s.derive("physics", "shepard_interval", toml::value<int64_t>(0));
        if (!s.has("physics", "wall_model"))
            s.derive("physics", "wall_model", toml::value<std::string>("force_only"));
    }
    // dx/2 by default: at spacing dx the wall is rough on the scale of the force's range r0 = dx
    // and carries fluid weight by friction (README, "Boundary spacing").
    cfg.boundary_spacing = s.has("particles", "boundary_spacing")
                               ? s.num("particles", "boundary_spacing")
                               : (paper_model ? 1.0 : 0.5) * cfg.dx;

    // Fluid blocks first: the derived defaults need the water depth.
    const auto* fluids = doc.get_as<toml::array>("fluid");
    if (!fluids || fluids->empty())
        fail(o.file(), "the case has no [[fluid]] block; add one, e.g. [[fluid]] min = [0, 0] "
                       "max = [0.5, 0.5]");
    struct Block {
        double x0, y0, x1, y1;
        std::size_t nx, ny;
    };
    std::vector<Block> blocks;
    for (std::size_t b = 0; b < fluids->size(); ++b) {
        const auto& t = *(*fluids)[b].as_table();
        const std::string where = o.at((*fluids)[b]);
        if (!t.contains("min") || !t.contains("max"))
            fail(where, fmt::format("fluid.{} needs both 'min' and 'max' corners", b));
        const auto lo = pair(*t.get("min")), hi = pair(*t.get("max"));
        Block blk{lo[0], lo[1], hi[0], hi[1], 0, 0};
        const double wx = (blk.x1 - blk.x0) / cfg.dx, wy = (blk.y1 - blk.y0) / cfg.dx;
        if (!(wx >= 0.999) || !(wy >= 0.999))
            fail(o.at(*t.get("max")), fmt::format("fluid.{}: max must exceed min by at least one "
                                                  "particles.dx = {} in x and y",
                                                  b, cfg.dx));
        // Before the counts are cast to integers: a tiny dx (1e-302) overflows std::size_t.
        if (wx * wy > kMaxParticles)
            fail(where, fmt::format("fluid.{} would hold {:.3g} particles; more than {:g} is not "
                                    "supported (increase particles.dx)",
                                    b, wx * wy, kMaxParticles));
        // A block that is not a whole number of spacings holds the largest lattice that fits,
        // from its min corner (so a block against a wall stays against it, and one ending at a
        // wall or gate never runs into it); the note says what was built.
        blk.nx = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(wx + 1e-6)));
        blk.ny = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(wy + 1e-6)));
        if (std::abs(wx - double(blk.nx)) > 1e-6 || std::abs(wy - double(blk.ny)) > 1e-6) {
            const double asked_x = blk.x1 - blk.x0, asked_y = blk.y1 - blk.y0;
            blk.x1 = blk.x0 + double(blk.nx) * cfg.dx;
            blk.y1 = blk.y0 + double(blk.ny) * cfg.dx;
            sc.notes.push_back(fmt::format(
                "fluid.{}: {:.6g} x {:.6g} m is not a whole number of particles.dx = {} m; "
                "filled with {} x {} particles, {:.6g} x {:.6g} m from its min corner",
                b, asked_x, asked_y, cfg.dx, blk.nx, blk.ny, blk.x1 - blk.x0, blk.y1 - blk.y0));
        }
        blocks.push_back(blk);
        sc.water_depth = std::max(sc.water_depth, blk.y1);
    }

    PhysicsParams& ph = cfg.physics;
    ph.rho0 = s.num("physics", "rho0");
    ph.gravity = s.num("physics", "gravity");
    const double gH = std::max(ph.gravity, 1e-9) * sc.water_depth;
    if (s.has("physics", "c0"))
        ph.c0 = s.num("physics", "c0");
    else {
        ph.c0 = s.num("physics", "c0_factor") * std::sqrt(gH);
        if (!(ph.gravity > 0) || !(ph.c0 > 0))
            fail(s.where("physics", "c0"), "physics.c0 cannot be derived (no gravity or no water "
                                           "depth); set physics.c0");
        s.derive("physics", "c0", toml::value<double>(ph.c0));
    }
    const std::string kernel = s.str("physics", "kernel");
    ph.kernel = kernel == "wendland_c2" ? KernelType::WendlandC2 : KernelType::CubicSpline;
    ph.eos = s.str("physics", "eos") == "tait" ? EosType::Tait : EosType::Linear;
    ph.tait_gamma = s.num("physics", "tait_gamma");
    ph.alpha = s.num("physics", "alpha");
    ph.beta = s.num("physics", "beta");
    ph.delta = s.num("physics", "delta");
    ph.delta_hydrostatic = s.boolean("physics", "delta_hydrostatic");
    ph.boundary = s.str("physics", "boundary") == "lennard_jones" ? BoundaryModel::LennardJones
                                                                  : BoundaryModel::TangMao;
    ph.wall_model =
        s.str("physics", "wall_model") == "adami" ? WallModel::Adami : WallModel::ForceOnly;
    ph.A = s.num("physics", "A");
    ph.n = s.num("physics", "n");
    ph.r0 = s.has("physics", "r0") ? s.num("physics", "r0") : cfg.dx;
    ph.D = s.has("physics", "D") ? s.num("physics", "D") : 5.0 * gH;
    ph.n1 = s.num("physics", "n1");
    ph.n2 = s.num("physics", "n2");
    if (ph.n2 >= ph.n1)
        fail(s.where("physics", "n2"), fmt::format("physics.n2 = {} must be smaller than "
                                                   "physics.n1 = {} (eq. 6 must repel)",
                                                   ph.n2, ph.n1));
    ph.energy = s.boolean("physics", "energy");
    ph.xsph = s.num("physics", "xsph");
    ph.shifting = s.str("physics", "shifting") == "delta_plus" ? ShiftingModel::DeltaPlus
                                                               : ShiftingModel::None;
    ph.shifting_mach = s.num("physics", "shifting_mach");
    ph.shepard_interval = s.integer("physics", "shepard_interval");
    ph.density_guard = s.num("physics", "density_guard");
    ph.max_lost_fraction = s.num("physics", "max_lost_fraction");
    if (!s.has("particles", "boundary_spacing"))
        s.derive("particles", "boundary_spacing", toml::value<double>(cfg.boundary_spacing));
    if (!s.has("physics", "r0"))
        s.derive("physics", "r0", toml::value<double>(ph.r0));
    if (!s.has("physics", "D"))
        s.derive("physics", "D", toml::value<double>(ph.D));

    // Settings known to be poor run, with a warning before anything runs.
    if (ph.gravity > 0 && sc.water_depth > 0 && ph.c0 < 10.0 * std::sqrt(gH) * (1 - 1e-9))
        sc.notes.push_back(fmt::format(
            "warning: physics.c0 = {:.4g} m/s is below 10 sqrt(g H) = {:.4g} m/s for this "
            "{:.3g} m deep water: the density varies by about g H / c0^2 = {:.1f} % (over 1 %), "
            "so the flow is noticeably compressible",
            ph.c0, 10.0 * std::sqrt(gH), sc.water_depth, 100.0 * gH / (ph.c0 * ph.c0)));
    if (cfg.h_factor < 1.2 || cfg.h_factor > 1.5)
        sc.notes.push_back(fmt::format(
            "warning: particles.h_factor = {} is outside the usual 1.2..1.5 for these kernels: "
            "below, a particle has too few neighbours (noisy sums); above, the cost grows as "
            "h_factor^2 and the kernel smooths the surface",
            cfg.h_factor));
    if (cfg.boundary_spacing > ph.r0 * (1 + 1e-9))
        sc.notes.push_back(fmt::format(
            "warning: particles.boundary_spacing = {} m is wider than the boundary force's range "
            "physics.r0 = {} m: fluid particles can slip between wall particles (README "
            "\"Boundary spacing\")",
            cfg.boundary_spacing, ph.r0));

    TimeParams& tp = cfg.time;
    tp.end = s.num("time", "end");
    tp.cfl = s.num("time", "cfl");
    tp.force_factor = s.num("time", "force_factor");
    tp.adaptive = s.boolean("time", "adaptive");
    tp.dt = s.num("time", "dt");
    tp.relax = s.num("time", "relax");
    tp.relax_tau = s.num("time", "relax_tau");
    tp.integrator = s.str("time", "integrator") == "leapfrog" ? IntegratorType::Leapfrog
                                                              : IntegratorType::PredictorCorrector;

    OutputPlan& op = sc.output;
    // Panels after time.end are dropped with a note, so that shortening a run is one --set.
    std::vector<double> late_panels;
    for (double t : s.list("output", "times"))
        (t > tp.end + 1e-12 ? late_panels : op.times).push_back(t);
    if (!late_panels.empty())
        sc.notes.push_back(fmt::format("output.times: {} panel(s) after time.end = {} s dropped "
                                       "({} s); the figure shows the other {}",
                                       late_panels.size(), tp.end, fmt::join(late_panels, ", "),
                                       op.times.size()));
    std::sort(op.times.begin(), op.times.end());
    op.frame_interval = s.num("output", "frame_interval");
    op.metrics_interval = s.num("output", "metrics_interval");
    for (const char* key : {"frame_interval", "metrics_interval"}) {
        const double interval =
            std::string_view(key) == "frame_interval" ? op.frame_interval : op.metrics_interval;
        if (interval > 0 && tp.end / interval > kMaxEvents)
            fail(s.where("output", key),
                 fmt::format("output.{} = {} s over time.end = {} s means {:.3g} outputs; at "
                             "most {:g} are allowed: raise output.{} or lower time.end",
                             key, interval, tp.end, tp.end / interval, kMaxEvents, key));
    }
    op.fps = s.integer("output", "fps");
    op.movie = s.boolean("output", "movie");
    op.gif = s.boolean("output", "gif");
    op.gif_width = s.integer("output", "gif_width");
    op.frames = s.boolean("output", "frames");
    op.figure = s.boolean("output", "figure");
    op.vtk = s.boolean("output", "vtk");
    op.snapshot_format = s.str("output", "snapshot_format");
    op.checkpoint_interval = s.num("output", "checkpoint_interval");
    op.figure_columns = s.integer("output", "figure_columns");
    op.figure_dpi = s.num("output", "figure_dpi");
    op.figure_width_cm = s.num("output", "figure_width_cm");
    if (s.has("output", "figure_width")) {
        op.figure_width = s.integer("output", "figure_width");
        const double given_cm = op.figure_width_cm;
        const bool both = s.has("output", "figure_width_cm");
        // Both given (an effective case file lists both) is fine when they agree.
        if (both && std::lround(given_cm / 2.54 * op.figure_dpi) != op.figure_width)
            fail(s.where("output", "figure_width"),
                 fmt::format("output.figure_width = {} px and output.figure_width_cm = {} cm "
                             "disagree at output.figure_dpi = {} ({:.0f} px); give one of them: "
                             "the pixel width is figure_width_cm / 2.54 * figure_dpi",
                             op.figure_width, given_cm, op.figure_dpi,
                             given_cm / 2.54 * op.figure_dpi));
        if (!both) {
            op.figure_width_cm = op.figure_width / op.figure_dpi * 2.54;
            s.derive("output", "figure_width_cm", toml::value<double>(op.figure_width_cm));
        }
    } else {
        const double px = op.figure_width_cm / 2.54 * op.figure_dpi;
        const KeySpec* spec = schema::find("output", "figure_width");
        if (px < spec->lo || px > spec->hi)
            fail(s.where("output", "figure_width_cm"),
                 fmt::format("output.figure_width_cm = {} cm at output.figure_dpi = {} is {:.0f} "
                             "pixels; the sheet must be {:g} to {:g} pixels wide",
                             op.figure_width_cm, op.figure_dpi, px, spec->lo, spec->hi));
        op.figure_width = static_cast<int>(std::lround(px));
        s.derive("output", "figure_width", toml::value<std::int64_t>(op.figure_width));
    }
    op.figure_formats = s.strings("output", "figure_format");
    op.crf = s.integer("output", "crf");
    op.preset = s.str("output", "preset");

    RenderSettings& rs = sc.render;
    rs.width = s.integer("output", "width");
    rs.height = s.integer("output", "height");
    if ((op.movie || op.gif) && op.frame_interval > 0 && (rs.width % 2 || rs.height % 2))
        fail(s.where("output", rs.width % 2 ? "width" : "height"),
             fmt::format("output.width and output.height must be even for H.264 video (got {}x{})",
                         rs.width, rs.height));
    rs.mode = s.str("render", "mode");
    rs.field_threshold = s.num("render", "field_threshold");
    rs.kernel = kernel; // the field image interpolates with the run's own kernel and h
    rs.h_factor = cfg.h_factor;
    rs.style = s.str("render", "style");
    rs.colormap = s.str("render", "colormap");
    rs.color_by = s.str("render", "color_by");
    auto range = [&](const char* key, std::array<double, 2> dflt) {
        std::array<double, 2> r = dflt;
        if (s.has("render", key)) {
            r = pair(s.node("render", key));
            s.checkRange("render", key, r[0]);
            s.checkRange("render", key, r[1]);
            if (!(r[1] > r[0]))
                fail(s.where("render", key),
                     fmt::format("render.{} = [{}, {}] must be increasing", key, r[0], r[1]));
        } else {
            toml::array a{r[0], r[1]};
            s.derive("render", key, a);
        }
        return r;
    };
    const double hydro_p = ph.rho0 * gH;
    const auto pr = range("pressure_range", {0.0, hydro_p});
    const auto sr = range("speed_range", {0.0, 2.0 * std::sqrt(gH)});
    const auto dr =
        range("density_range", {0.99 * ph.rho0, 1.01 * ph.rho0 + hydro_p / (ph.c0 * ph.c0)});
    const auto& chosen = rs.color_by == "speed" ? sr : rs.color_by == "density" ? dr : pr;
    rs.range_min = chosen[0];
    rs.range_max = chosen[1];
    rs.boundary_color = s.str("render", "boundary_color");
    rs.background = s.str("render", "background");
    for (const char* key : {"boundary_color", "background"}) {
        const std::string c = s.str("render", key);
        if (c.size() != 7 || c[0] != '#' ||
            c.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
            fail(s.where("render", key), fmt::format("render.{} = \"{}\" is not a colour; write "
                                                     "\"#rrggbb\", e.g. \"#8c5a3c\"",
                                                     key, c));
    }
    rs.colorbar = s.boolean("render", "colorbar");
    rs.time_label = s.boolean("render", "time_label");
    rs.axes = s.boolean("render", "axes");
    rs.figure_axes = s.boolean("render", "figure_axes");
    rs.panel_letters = s.boolean("render", "panel_letters");
    rs.title = s.str("render", "title");
    rs.backend = s.str("render", "backend");

    MetricsSpec& ms = sc.metrics;
    const std::string mk = s.str("metrics", "kind");
    ms.kind = mk == "dam_break"     ? MetricsSpec::Kind::DamBreak
              : mk == "bore"        ? MetricsSpec::Kind::Bore
              : mk == "hydrostatic" ? MetricsSpec::Kind::Hydrostatic
                                    : MetricsSpec::Kind::None;
    ms.min_neighbours = s.integer("metrics", "min_neighbours");
    ms.column_band = s.has("metrics", "column_band") ? s.num("metrics", "column_band") : 2 * cfg.dx;
    ms.pond_depth = s.num("metrics", "pond_depth");
    ms.bore_threshold = s.num("metrics", "bore_threshold");
    const auto bw = s.list("metrics", "bore_window");
    ms.bore_window_near = bw[0];
    ms.bore_window_far = bw[1];

    // Geometry -> particles. Fluid first, with hydrostatic density below each block's surface.
    ParticleSet& ps = sc.particles;
    std::vector<geometry::Vec2> fluid_pts;
    std::vector<double> fluid_rho;
    std::vector<std::uint8_t> fluid_edge; // on its block's outermost row or column
    for (const Block& b : blocks) {
        const std::vector<double> rows = compressedRows(b.y0, b.ny, cfg.dx, ph);
        const std::vector<double> rho = rowDensities(rows, cfg.dx, ph);
        for (std::size_t j = 0; j < b.ny; ++j)
            for (std::size_t i = 0; i < b.nx; ++i) {
                const double x = b.x0 + (double(i) + 0.5) * cfg.dx;
                fluid_pts.push_back({x, rows[j]});
                fluid_rho.push_back(rho[j]);
                fluid_edge.push_back(i == 0 || j == 0 || i + 1 == b.nx || j + 1 == b.ny);
            }
        sc.fluid_blocks.push_back({b.x0, b.y0, b.x1, b.y1, b.nx, b.ny});
    }
    // The hydrostatic start must itself pass the density guard, or the run would stop at once.
    for (const double rho : fluid_rho)
        if (!(std::abs(rho / ph.rho0 - 1.0) <= ph.density_guard)) {
            const double c0_min = std::sqrt(ph.rho0 * gH / (ph.rho0 * ph.density_guard));
            fail(s.where("physics", "c0"),
                 fmt::format("physics.c0 = {:.4g} m/s is too small for {:.3g} m of water: the "
                             "hydrostatic start would reach density {:.4g} kg/m^3, beyond "
                             "physics.density_guard = {}; use c0 >= {:.3g} m/s (10 sqrt(g H) = "
                             "{:.3g} m/s is the usual choice)",
                             ph.c0, sc.water_depth, rho, ph.density_guard, c0_min,
                             10.0 * std::sqrt(gH)));
        }
    // Walls first, then obstacles, then gates: where a gate shares a point with a wall the
    // wall's particle is the one kept, so removing the gate leaves the wall whole.
    std::vector<geometry::Vec2> bnd, gates;
    if (const auto* walls = doc.get_as<toml::array>("wall")) {
        for (std::size_t w = 0; w < walls->size(); ++w) {
            const auto& t = *(*walls)[w].as_table();
            if (!t.contains("points"))
                fail(o.at((*walls)[w]), fmt::format("wall.{} needs 'points'", w));
            const double off =
                t.contains("offset") ? t.get("offset")->value<double>().value() : 0.5 * cfg.dx;
            const auto face = points(*t.get("points"));
            if (face.size() < 2)
                fail(o.at(*t.get("points")),
                     fmt::format("wall.{}.points needs at least 2 points", w));
            const auto pts = geometry::offsetPolyline(face, off);
            const double sp = t.contains("spacing") ? t.get("spacing")->value<double>().value()
                                                    : cfg.boundary_spacing;
            const bool gate = t.contains("gate") && t.get("gate")->value<bool>().value();
            if (expectedBoundaryCount(pts, sp, false, false) > kMaxParticles)
                fail(o.at(*t.get("points")),
                     fmt::format("wall.{} would need more than {:g} particles at spacing {} m; "
                                 "raise particles.boundary_spacing (or wall.{}.spacing) or "
                                 "shorten the wall",
                                 w, kMaxParticles, sp, w));
            if (gate) {
                geometry::appendPolyline(gates, pts, sp);
            } else {
                const auto before = bnd.size();
                geometry::appendPolyline(bnd, pts, sp);
                sc.n_wall_particles += bnd.size() - before;
            }
        }
    }
    if (const auto* obs = doc.get_as<toml::array>("obstacle")) {
        for (std::size_t k = 0; k < obs->size(); ++k) {
            const auto& t = *(*obs)[k].as_table();
            if (!t.contains("vertices"))
                fail(o.at((*obs)[k]), fmt::format("obstacle.{} needs 'vertices'", k));
            const double off =
                t.contains("offset") ? t.get("offset")->value<double>().value() : 0.5 * cfg.dx;
            const auto verts = geometry::offsetPolygon(points(*t.get("vertices")), off);
            const std::string shape =
                t.contains("shape") ? t.get("shape")->value<std::string>().value() : "polygon";
            if (shape != "triangle" && shape != "polygon")
                fail(o.at(*t.get("shape")),
                     fmt::format("obstacle.{}.shape = \"{}\" is not allowed; "
                                 "allowed values: triangle, polygon",
                                 k, shape));
            if ((shape == "triangle" && verts.size() != 3) || verts.size() < 3)
                fail(o.at(*t.get("vertices")),
                     fmt::format("obstacle.{}: a {} needs {} vertices, got {}", k, shape,
                                 shape == "triangle" ? "3" : "at least 3", verts.size()));
            const double sp = t.contains("spacing") ? t.get("spacing")->value<double>().value()
                                                    : cfg.boundary_spacing;
            const bool filled = t.contains("fill") ? t.get("fill")->value<bool>().value() : true;
            if (expectedBoundaryCount(verts, sp, true, filled) > kMaxParticles)
                fail(o.at(*t.get("vertices")),
                     fmt::format("obstacle.{} would need more than {:g} particles at spacing {} m; "
                                 "raise its spacing or set fill = false",
                                 k, kMaxParticles, sp));
            const auto before = bnd.size();
            geometry::appendPolygon(bnd, verts, sp, filled);
            sc.n_obstacle_particles += bnd.size() - before;
        }
    }
    const std::size_t n_fixed = bnd.size();
    bnd.insert(bnd.end(), gates.begin(), gates.end());
    const auto kept =
        geometry::removeDuplicates(bnd, 1e-3 * std::min(cfg.dx, cfg.boundary_spacing));
    std::vector<std::uint8_t> is_gate(bnd.size(), 0);
    std::size_t n_kept_fixed = 0;
    for (std::size_t k = 0; k < kept.size(); ++k) {
        is_gate[k] = kept[k] >= n_fixed;
        n_kept_fixed += !is_gate[k];
    }
    std::size_t n_kept_walls = 0;
    Bounds walls_box{1e300, 1e300, -1e300, -1e300};
    for (std::size_t k = 0; k < kept.size(); ++k)
        if (kept[k] < sc.n_wall_particles) {
            ++n_kept_walls;
            walls_box = {std::min(walls_box.xmin, bnd[k].x), std::min(walls_box.ymin, bnd[k].y),
                         std::max(walls_box.xmax, bnd[k].x), std::max(walls_box.ymax, bnd[k].y)};
        }
    sc.n_wall_particles = n_kept_walls;
    sc.n_obstacle_particles = n_kept_fixed - n_kept_walls;
    sc.n_gate_particles = bnd.size() - n_kept_fixed;
    // A gate with time.relax = 0 is removed at t = 0 straight away: a cold start.

    // A fluid particle sitting on a boundary particle cannot be right: say which block. The
    // boundary points go into a cell grid so the check stays linear in the particle count.
    const double min_gap = 0.5 * std::min(cfg.dx, cfg.boundary_spacing);
    const bool walls_contain = n_kept_walls > 0 && walls_box.width() >= 2.0 * cfg.dx;
    // A grid these checks cannot build (a domain too large for its cells) is bad input.
    auto buildGrid = [&](NeighbourGrid& g, const std::vector<double>& gx,
                         const std::vector<double>& gy, double cell, const Bounds& box,
                         const char* what) {
        try {
            g.build(gx.data(), gy.data(), gx.size(), nullptr, cell, box);
        } catch (const InputError&) {
            throw;
        } catch (const Error& err) {
            fail(o.file(), fmt::format("{} span {:.4g} x {:.4g} m: {}", what, box.width(),
                                       box.height(), err.what()));
        }
    };
    // Two fluid particles closer than half a spacing (overlapping [[fluid]] blocks) would sit
    // on each other for good: a pair at r = 0 has no direction, so no force separates them.
    {
        std::vector<double> fx(fluid_pts.size()), fy(fluid_pts.size());
        Bounds fb{1e300, 1e300, -1e300, -1e300};
        for (std::size_t p = 0; p < fluid_pts.size(); ++p) {
            fx[p] = fluid_pts[p].x;
            fy[p] = fluid_pts[p].y;
            fb = {std::min(fb.xmin, fx[p]), std::min(fb.ymin, fy[p]), std::max(fb.xmax, fx[p]),
                  std::max(fb.ymax, fy[p])};
        }
        NeighbourGrid fgrid;
        buildGrid(fgrid, fx, fy, cfg.dx, fb, "the [[fluid]] blocks");
        std::vector<std::size_t> block_of;
        for (std::size_t b = 0; b < blocks.size(); ++b)
            block_of.insert(block_of.end(), blocks[b].nx * blocks[b].ny, b);
        // Fluid beyond the walls' particle lines (left, right or below) would count as lost
        // at the first step: the block is outside the tank. (A lone divider, with no width,
        // has fluid on both sides and contains nothing.)
        if (walls_contain)
            for (std::size_t p = 0; p < fluid_pts.size(); ++p) {
                const auto& f = fluid_pts[p];
                const char* side = f.x < walls_box.xmin - min_gap   ? "left of"
                                   : f.x > walls_box.xmax + min_gap ? "right of"
                                   : f.y < walls_box.ymin - min_gap ? "below"
                                                                    : nullptr;
                if (side)
                    fail(o.file(),
                         fmt::format("fluid.{} lies outside the walls: its particle at ({:.4f}, "
                                     "{:.4f}) m is {} the walls' particles, which span x = "
                                     "{:.4f} .. {:.4f} m from y = {:.4f} m; move the block "
                                     "between the walls (or extend the [[wall]] points)",
                                     block_of[p], f.x, f.y, side, walls_box.xmin, walls_box.xmax,
                                     walls_box.ymin));
            }
        const double gap = 0.5 * cfg.dx;
        for (std::size_t p = 0; p < fluid_pts.size(); ++p)
            fgrid.forEachCandidate(fx[p], fy[p], [&](std::size_t q) {
                if (q > p && std::abs(fx[p] - fx[q]) < gap && std::abs(fy[p] - fy[q]) < gap)
                    fail(o.file(),
                         fmt::format("fluid.{} and fluid.{} overlap: they put two fluid particles "
                                     "at ({:.4f}, {:.4f}) m, closer than half a spacing; make the "
                                     "blocks meet edge to edge instead",
                                     block_of[p], block_of[q], fx[p], fy[p]));
            });
    }
    if (!bnd.empty()) {
        std::vector<double> bx(bnd.size()), by(bnd.size());
        Bounds bb{1e300, 1e300, -1e300, -1e300};
        for (std::size_t k = 0; k < bnd.size(); ++k) {
            bx[k] = bnd[k].x;
            by[k] = bnd[k].y;
            bb = {std::min(bb.xmin, bx[k]), std::min(bb.ymin, by[k]), std::max(bb.xmax, bx[k]),
                  std::max(bb.ymax, by[k])};
        }
        // Cells at least the search radius wide, and no more than ~2 per boundary point (points
        // on a line, with no area, get cells along its length).
        const double area = std::max(bb.width() * bb.height(), 1e-300);
        const double per = 2.0 * double(bnd.size());
        const double cell = std::max(
            {2.0 * min_gap, std::sqrt(area / per), std::max(bb.width(), bb.height()) / per});
        NeighbourGrid grid;
        buildGrid(grid, bx, by, cell, bb, "the walls and obstacles");
        // A block edge that lands on a wall's particle line (a block laid out for one dx run at
        // another: the bore's pond starts one 0.01 m column after the gate) loses that row or
        // column, with a note; a particle deeper inside a block on a boundary particle means
        // the geometry is wrong, and is an error.
        std::vector<std::uint8_t> drop(fluid_pts.size(), 0);
        std::size_t dropped = 0;
        for (std::size_t p = 0; p < fluid_pts.size(); ++p) {
            const auto& f = fluid_pts[p];
            grid.forEachCandidate(f.x, f.y, [&](std::size_t k) {
                if (!(std::abs(f.x - bx[k]) < min_gap && std::abs(f.y - by[k]) < min_gap))
                    return;
                if (!fluid_edge[p])
                    fail(o.file(),
                         fmt::format("a fluid particle at ({:.4f}, {:.4f}) m lies within {} m of a "
                                     "boundary particle at ({:.4f}, {:.4f}) m: a [[fluid]] block "
                                     "overlaps a [[wall]] or [[obstacle]]; move one of them",
                                     f.x, f.y, min_gap, bx[k], by[k]));
                dropped += !drop[p];
                drop[p] = 1;
            });
        }
        if (dropped > 0) {
            std::size_t w = 0;
            for (std::size_t p = 0; p < fluid_pts.size(); ++p)
                if (!drop[p]) {
                    fluid_pts[w] = fluid_pts[p];
                    fluid_rho[w] = fluid_rho[p];
                    ++w;
                }
            fluid_pts.resize(w);
            fluid_rho.resize(w);
            if (fluid_pts.empty())
                fail(o.file(), fmt::format("at particles.dx = {} m every fluid particle lies on a "
                                           "wall's particles: the case has no fluid left; "
                                           "choose a smaller particles.dx",
                                           cfg.dx));
            sc.notes.push_back(fmt::format(
                "{} fluid particle(s) on a block's edge fell within {} m of a wall's particles "
                "at particles.dx = {} m and were left out",
                dropped, min_gap, cfg.dx));
        }
    }

    ps.n_fluid = fluid_pts.size();
    sc.n_fluid_particles = ps.n_fluid;
    ps.resize(fluid_pts.size() + bnd.size());
    Bounds box{1e300, 1e300, -1e300, -1e300};
    auto grow = [&](double x, double y) {
        box.xmin = std::min(box.xmin, x);
        box.ymin = std::min(box.ymin, y);
        box.xmax = std::max(box.xmax, x);
        box.ymax = std::max(box.ymax, y);
    };
    for (std::size_t i = 0; i < fluid_pts.size(); ++i) {
        ps.x[i] = fluid_pts[i].x;
        ps.y[i] = fluid_pts[i].y;
        ps.rho[i] = fluid_rho[i];
        ps.kind[i] = ParticleKind::Fluid;
        grow(ps.x[i], ps.y[i]);
    }
    for (std::size_t k = 0; k < bnd.size(); ++k) {
        const std::size_t i = ps.n_fluid + k;
        ps.x[i] = bnd[k].x;
        ps.y[i] = bnd[k].y;
        ps.rho[i] = ph.rho0;
        ps.kind[i] = ParticleKind::Boundary;
        ps.gate[i] = is_gate[k];
        grow(ps.x[i], ps.y[i]);
    }
    const double pad = 0.5 * std::max(cfg.dx, cfg.boundary_spacing);
    sc.view = {box.xmin - pad, box.ymin - pad, box.xmax + pad, box.ymax + pad};
    const double margin = 2.0 * std::max(cfg.dx, cfg.boundary_spacing);
    sc.domain = {box.xmin - margin, box.ymin - margin, box.xmax + margin,
                 box.ymax + std::max(margin, 0.5 * box.height())};
    // Fluid is lost beyond the walls' particle lines (above, only beyond the domain's top).
    // The solver's finest grid (cells of r0 for the boundary force, 2h for the pairs) must
    // fit; refuse here, naming the keys, rather than fail once the run has started.
    {
        const double finest = std::min(std::max(ph.r0, 1e-12), 2.0 * cfg.h());
        const double cells = NeighbourGrid::cellCount(sc.domain, finest);
        if (!(cells <= NeighbourGrid::kMaxCells))
            fail(o.file(),
                 fmt::format("the case spans {:.4g} x {:.4g} m, which at a neighbour cell of "
                             "{:.3g} m (the smaller of physics.r0 and 2 h) needs {:.3g} cells, "
                             "more than the {:.3g} supported; shrink the [[wall]] and [[fluid]] "
                             "extent or raise particles.dx",
                             sc.domain.width(), sc.domain.height(), finest, cells,
                             NeighbourGrid::kMaxCells));
    }
    sc.containment = walls_contain
                         ? Bounds{walls_box.xmin, walls_box.ymin, walls_box.xmax, sc.domain.ymax}
                         : sc.domain;

    const toml::table eff = s.effective();
    std::ostringstream t1, t2;
    t1 << toml::toml_formatter{eff};
    t2 << toml::json_formatter{eff};
    sc.effective_toml = t1.str();
    sc.effective_json = t2.str();
    return sc;
}

} // namespace

Override parseOverride(const std::string& text) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(
            fmt::format("--set '{}': expected key=value, e.g. --set physics.alpha=0.05", text));
    auto trim = [](std::string s) {
        const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
        return a == std::string::npos ? std::string{} : s.substr(a, b - a + 1);
    };
    return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

Scene loadSceneFromString(const std::string& text, const std::string& origin,
                          const std::vector<Override>& overrides) {
    Origins o(origin);
    toml::table doc = parseToml(text, origin);
    checkDocument(doc, o);
    std::vector<toml::table> keep;
    keep.reserve(overrides.size());
    for (const auto& ov : overrides)
        applyOverride(doc, ov, o, keep);
    std::string stem = std::filesystem::path(origin).stem().string();
    Scene sc = build(std::move(doc), o, stem.empty() ? "case" : stem);
    sc.source = origin;
    return sc;
}

/// The largest case file loadScene reads: 1 MiB (the shipped cases are 2-3 kB).
constexpr std::uintmax_t kMaxCaseFileBytes = 1u << 20;

Scene loadScene(const std::filesystem::path& path, const std::vector<Override>& overrides) {
    // Checked before opening: a FIFO would block the open, a device (/dev/zero) never ends.
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(st))
        throw InputError(fmt::format("cannot open case file '{}': {}", path.string(),
                                     ec && ec != std::errc::no_such_file_or_directory
                                         ? ec.message()
                                         : std::string("no such file")));
    if (!std::filesystem::is_regular_file(st))
        throw InputError(fmt::format(
            "cannot open case file '{}': not a regular file ({}); give a TOML file", path.string(),
            std::filesystem::is_directory(st) ? "a directory" : "a device, FIFO or socket"));
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxCaseFileBytes)
        throw InputError(fmt::format("case file '{}' is {} bytes, more than the limit of {} bytes "
                                     "(1 MiB); a case file is a few kB of TOML",
                                     path.string(), size, kMaxCaseFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(
            fmt::format("cannot open case file '{}': permission denied", path.string()));
    // Read at most one byte past the limit, in case the file grows while being read.
    std::string text(kMaxCaseFileBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad())
        throw InputError(fmt::format("cannot read case file '{}'", path.string()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxCaseFileBytes)
        throw InputError(fmt::format("case file '{}' is more than the limit of {} bytes (1 MiB)",
                                     path.string(), kMaxCaseFileBytes));
    if (text.find('\0') != std::string::npos)
        throw InputError(
            fmt::format("case file '{}' holds NUL bytes: not a TOML text file", path.string()));
    return loadSceneFromString(text, path.string(), overrides);
}

std::string caseKeyReference() {
    std::string out = "| key | type | default | range / values | unit | meaning |\n"
                      "|---|---|---|---|---|---|\n";
    for (const auto& k : schema::keys()) {
        std::string range;
        if (!k.choices.empty())
            range = join(k.choices);
        else if (k.type == Type::Float || k.type == Type::Int) {
            KeySpec bare = k; // the unit has its own column
            bare.unit = {};
            range = rangeText(bare);
        }
        std::string table(k.table);
        if (table.ends_with("[]"))
            table = table.substr(0, table.size() - 2) + ".N";
        out += fmt::format(
            "| `{}.{}` | {} | {} | {} | {} | {} |\n", table, k.key, schema::typeName(k.type),
            k.default_toml.empty() ? std::string(k.derived) : std::string(k.default_toml), range,
            k.unit, k.help);
    }
    return out;
}

} // namespace sph

namespace sph {

// Chosen from the measured cost/accuracy trade of both shipped cases (README "Quality presets"
// and docs/VALIDATION.md, regenerated by scripts/validation_report.sh): the spacing is what
// moves cost and error; within the stable range CFL, the integrator and the boundary force
// barely move either. "fine" raises c0 to 15 sqrt(gH): at dx = 0.005 m with 10 sqrt(gH) the dam
// break's density spans -10 % .. +11 % and the bore runs 3.1 % fast, against +0.9 % (with walls
// in eq. (7) only, the dam's impact on the far wall even passed the density guard at t = 0.50 s).
const std::vector<QualityPreset>& qualityPresets() {
    static const std::vector<QualityPreset> p = {
        {"draft",
         {"particles.dx=0.02"},
         "dx = 0.02 m: a quarter of the particles, for trying a scene out"},
        {"paper", {"particles.dx=0.01"}, "dx = 0.01 m: the paper's resolution (the cases' own)"},
        {"fine",
         {"particles.dx=0.005", "physics.c0_factor=15"},
         "dx = 0.005 m, c0 = 15 sqrt(gH): four times the paper's particles; at this resolution "
         "10 sqrt(gH) compresses the dam's impacts by up to 11 % and runs the bore 3 % fast"},
    };
    return p;
}

std::vector<std::string> qualitySets(const std::string& name) {
    if (name.empty())
        return {};
    std::vector<std::string_view> names;
    for (const auto& q : qualityPresets()) {
        if (q.name == name)
            return q.sets;
        names.push_back(q.name);
    }
    const std::string near = nearest(name, names);
    throw InputError(fmt::format("--quality '{}' is not a preset; the presets are draft, paper and "
                                 "fine{}",
                                 name,
                                 near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
}

std::string nearestName(std::string_view word, const std::vector<std::string_view>& candidates) {
    return nearest(word, candidates);
}

} // namespace sph
