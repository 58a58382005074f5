#pragma once
// A Scene is a validated case: solver settings, the initial particles, the output plan, render
// settings and the metrics to record. Built from a TOML case file by loadScene().
#include "sph/metrics.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"
#include "sph/render_settings.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sph {

struct FluidBlockInfo {
    double xmin, ymin, xmax, ymax;
    std::size_t columns, rows;
};

struct Scene {
    std::filesystem::path source; ///< the case file
    std::string name, title;
    std::string reference;        ///< publication reproduced, for messages
    long reference_particles = 0; ///< its total particle count (0 = unknown)
    long reference_boundary = 0;  ///< its boundary particle count (0 = unknown)
    SolverConfig solver;
    ParticleSet particles; ///< initial state, fluid first
    Bounds domain;         ///< walls and fluid, with a margin (lost-particle box)
    Bounds view;           ///< what a picture of the case shows
    OutputPlan output;
    RenderSettings render;
    MetricsSpec metrics;
    double water_depth = 0; ///< deepest fluid block's top (m), for the derived defaults
    std::vector<FluidBlockInfo> fluid_blocks;
    std::size_t n_wall_particles = 0, n_obstacle_particles = 0;
    std::size_t n_gate_particles = 0; ///< removed at t = 0 (not counted as boundary)
    std::string effective_toml;       ///< every setting after defaults and overrides, as TOML
    std::string effective_json;       ///< the same as JSON (for run.json)
};

struct Override {
    std::string key;   ///< dotted name, e.g. physics.alpha or fluid.0.max
    std::string value; ///< TOML value text; bare words are taken as strings
};

/// Parses "key=value" (from --set). Throws InputError naming the text when it has no '='.
Override parseOverride(const std::string& text);

/// Reads, validates and builds a case. Every problem throws InputError naming the file (or the
/// --set override), the line, the key, the allowed values and, for a misspelt key, the nearest
/// valid one.
Scene loadScene(const std::filesystem::path& path, const std::vector<Override>& overrides = {});

/// Same, from TOML text (`origin` names it in messages).
Scene loadSceneFromString(const std::string& toml_text, const std::string& origin,
                          const std::vector<Override>& overrides = {});

/// The documented key reference (table, key, type, default, range, meaning) as Markdown.
std::string caseKeyReference();

} // namespace sph
