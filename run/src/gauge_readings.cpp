#include "sph/run/gauge_readings.hpp"

#include "sph/gauges.hpp"
#include "sph/physics.hpp"

#include <cmath>
#include <fmt/format.h>

namespace sph::run {

std::vector<std::string> gaugeColumns(const std::vector<GaugeSpec>& gauges) {
    std::vector<std::string> cols;
    for (const GaugeSpec& g : gauges) {
        if (g.kind == GaugeKind::Velocity) {
            cols.push_back(g.name + "_u");
            cols.push_back(g.name + "_v");
        } else {
            cols.push_back(g.name);
        }
    }
    return cols;
}

GaugeRow readGauges(const Simulation& sim, const Scene& scene) {
    const ParticleSet& ps = sim.storedParticles();
    const SolverConfig& cfg = sim.config();
    // Only the fluid particles are read (they come first), in id order: a gauge's sums take
    // its particles in the gauge field's grid order, index order within a cell. Their pressure
    // from the EOS.
    const std::size_t nf = ps.n_fluid;
    const std::vector<std::uint32_t> slots = sim.fluidSlots();
    std::vector<double> x(nf), y(nf), rho(nf), p(nf), u(nf), v(nf);
    std::vector<std::uint8_t> lost(nf);
    for (std::size_t k = 0; k < nf; ++k) {
        const std::size_t i = slots[k];
        x[k] = ps.x[i];
        y[k] = ps.y[i];
        rho[k] = ps.rho[i];
        p[k] = pressureFromDensity(ps.rho[i], cfg.physics);
        u[k] = ps.u[i];
        v[k] = ps.v[i];
        lost[k] = ps.lost[i];
    }
    GaugeParticles gp;
    gp.n = nf;
    gp.x = x.data();
    gp.y = y.data();
    gp.particle_mass = cfg.mass();
    gp.rho = rho.data();
    gp.p = p.data();
    gp.u = u.data();
    gp.v = v.data();
    gp.skip = lost.data();
    const GaugeField field(gp, GaugeKernel{cfg.physics.kernel, cfg.h()});

    GaugeRow row;
    row.t = sim.time();
    for (const GaugeSpec& g : gaugesAt(scene.gauges, scene.moving_bodies, sim.time())) {
        const double gx = g.x, gy = g.y;
        if (g.kind == GaugeKind::Elevation) {
            row.values.push_back(field.elevation(gx, scene.render.field_threshold));
            continue;
        }
        const PointSample s = field.sample(gx, gy);
        if (g.kind == GaugeKind::Pressure) {
            row.values.push_back(s.pressure);
        } else {
            row.values.push_back(s.u);
            row.values.push_back(s.v);
        }
    }
    return row;
}

std::vector<GaugeSpec> gaugesAt(const std::vector<GaugeSpec>& gauges,
                                const std::vector<motion::MovingBody>& bodies, double t) {
    std::vector<GaugeSpec> out = gauges;
    for (GaugeSpec& g : out)
        if (g.body >= 0) {
            const motion::RigidState st = bodies[static_cast<std::size_t>(g.body)].motion.at(t);
            const motion::Vec2 moved = st.position({g.x, g.y});
            g.x = moved.x;
            g.y = moved.y;
        }
    return out;
}

std::string gaugesCsvHeader(const std::vector<GaugeSpec>& gauges) {
    std::string h = "t";
    for (const std::string& c : gaugeColumns(gauges))
        h += "," + c;
    return h;
}

std::string gaugesCsvRow(const GaugeRow& row) {
    std::string r = fmt::format("{:.9g}", row.t);
    for (double v : row.values)
        r += std::isnan(v) ? std::string(",nan") : fmt::format(",{:.9g}", v);
    return r;
}

} // namespace sph::run
