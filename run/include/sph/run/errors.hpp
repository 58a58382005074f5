#pragma once
// Error metrics of a run against its references, computed from its metrics rows: the numbers
// `sphmovie run` writes into run.json ("errors") and `sphmovie sweep` tabulates and plots.
// Which metrics a run has depends on its case's metrics.kind:
//   dam_break -- the surge front and the residual column height against Martin & Moyce (1952),
//                square column of width a (the first [[fluid]] block), dimensionless (units of a,
//                time T = t sqrt(g/a));
//   bore      -- bore speed and height against Stoker's wet-bed dam-break solution for the two
//                fluid blocks' depths (relative errors).
#include "sph/metrics.hpp"
#include "sph/scene.hpp"

#include <string>
#include <utility>
#include <vector>

namespace sph::run {

struct ErrorMetric {
    std::string name;    ///< column name in sweep.csv, e.g. "err_front_rms"
    double value;        ///< NaN when the run does not cover the metric's window
    std::string meaning; ///< one line with the unit and the window
};

/// Every error metric of the scene's kind (empty for kinds without a reference). `particles`
/// are the run's (or the scene's): the dam break's front is compared up to its obstacle's
/// boundary particles, which never move.
std::vector<ErrorMetric> errorMetrics(const Scene& scene, const ParticleSet& particles,
                                      const std::vector<Metrics>& rows);

/// Reference values the metrics were measured against, for plots and run.json ("reference").
std::vector<std::pair<std::string, double>> referenceValues(const Scene& scene);

/// Martin & Moyce (1952), square column: (T, Z) surge-front and (tau, H) column-height points
/// (tests/data/, compiled in).
const std::vector<std::pair<double, double>>& martinMoyceFront();
const std::vector<std::pair<double, double>>& martinMoyceHeight();

/// Linear interpolation of a metrics column at time t (clamped to the first and last rows).
double interpolateRows(const std::vector<Metrics>& rows, double t, double Metrics::*column);

} // namespace sph::run
