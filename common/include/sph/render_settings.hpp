#pragma once
// Render settings as plain data: cases/ fills them from the case file's [render] and [output]
// tables, render/ reads them. Neither module depends on the other.
#include <string>
#include <vector>

namespace sph {

struct RenderSettings {
    /// "particles" (a disc per particle) or "field" (the colour quantity interpolated with the
    /// run's kernel onto the pixels, drawn where the interpolated fluid fraction says there is
    /// fluid; render/include/sph/render/field.hpp)
    std::string mode = "particles";
    std::string style = "color";       ///< "color" (colour map) or "paper" (black on white)
    std::string colormap = "viridis";  ///< "viridis", "coolwarm" (diverging), "grey"
    std::string color_by = "pressure"; ///< "pressure", "speed", "density", "type"
    /// Fixed colour range in the quantity's SI unit (Pa, m/s, kg/m^3). When min == max the case
    /// loader fills it (pressure: 0 .. rho0 g H).
    double range_min = 0;
    double range_max = 0;
    std::string boundary_color = "#8c5a3c"; ///< boundary particles (hex RGB)
    std::string background = "#ffffff";
    bool colorbar = true;
    bool time_label = true;
    bool axes = false;          ///< axes in metres on movie frames and single frames
    bool figure_axes = true;    ///< axes in metres on figure sheets
    bool panel_letters = false; ///< "(a)", "(b)", ... before the figure panels' time labels
    /// Playback speed against real time shown after a movie frame's time label (fps times the
    /// simulated time between frames, e.g. 0.25 for 25 fps of 0.01 s); 0 = not shown.
    double playback = 0;
    std::string title; ///< optional title drawn on frames; empty = none
    int width = 1280;  ///< frame size in pixels
    int height = 720;
    // Field mode: what the case says about the kernel (a snapshot does not carry it).
    std::string kernel = "cubic_spline"; ///< physics.kernel: "cubic_spline" or "wendland_c2"
    double h_factor = 1.3;               ///< h = h_factor dx when the snapshot carries no h
    /// A pixel is fluid where sum_j m_j/rho_j W >= this. 0.5: on a lattice the sum falls to 1/2
    /// half a spacing beyond the outermost particles, which is where the fluid's volume ends.
    double field_threshold = 0.5;
    /// Headless OpenGL backend: "auto" (EGL, then OSMesa), "egl" or "osmesa". Where the
    /// pictures are drawn, not what they show: both give the same image on Mesa's llvmpipe.
    std::string backend = "auto";
};

struct OutputPlan {
    std::vector<double> times;      ///< figure panel times (s)
    double frame_interval = 0;      ///< simulated s between movie frames; 0 = no movie/frames
    double metrics_interval = 0.01; ///< simulated s between metrics.csv rows
    int fps = 30;
    bool movie = true;   ///< write movie.mp4 (needs frame_interval > 0)
    bool gif = false;    ///< write movie.gif
    int gif_width = 640; ///< movie.gif is shrunk to this width (aspect kept)
    bool frames = false; ///< write frames/NNNNN.png
    bool figure = true;  ///< write figure.png from `times`
    bool vtk = true;     ///< write .vtp + .pvd at snapshot times
    /// snapshots/ file format: "sphsnap" (NNNNN.sphsnap) or "h5part" (NNNNN.h5part, HDF5)
    std::string snapshot_format = "sphsnap";
    /// A checkpoint at the first output stop after every this much simulated time (s); 0 = only
    /// when interrupted. Checkpoints add no stops, so they never change the results.
    double checkpoint_interval = 0.05;
    int figure_columns = 3;
    /// Figure sheet width in pixels: figure_width_cm / 2.54 * figure_dpi unless set itself.
    int figure_width = 2008;
    double figure_width_cm = 17; ///< printed width of the sheet
    double figure_dpi = 300;     ///< print resolution: PNG pHYs, PDF/SVG page size, text sizes
    /// Figure files written: "png" (figure.png), "pdf", "svg" (figure.pdf, figure.svg: vector,
    /// the same layout).
    std::vector<std::string> figure_formats{"png"};
    int crf = 20;                    ///< H.264 constant rate factor
    std::string preset = "veryfast"; ///< H.264 encoder preset (x264's names)
};

} // namespace sph
