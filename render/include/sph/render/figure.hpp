#pragma once
// Figure sheets: several snapshots side by side for a paper or a report.
#include <string>
#include <vector>

#include "sph/image.hpp"
#include "sph/render/renderer.hpp"

namespace sph::render {

/// A grid of panels (row-major, `columns` per row), each rendered by `renderer` without its own
/// colour bar or title, with a "t = ..." label above it; one shared colour bar (when
/// settings.colorbar and style "color") at the right; `title` centred on top (empty = none).
/// The sheet is max(width_px, 1800) pixels wide (print resolution); its height follows from the
/// domain's aspect ratio. Panels keep settings.axes. White background around the panels.
/// Throws sph::InputError for no panels or columns < 1.
Image composeFigure(Renderer& renderer, const std::vector<Snapshot>& panels,
                    const RenderSettings& settings, const std::string& title, int columns,
                    int width_px);

} // namespace sph::render
