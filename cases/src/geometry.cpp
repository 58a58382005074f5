#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace sph::geometry {

void appendPolyline(std::vector<Vec2>& out, const std::vector<Vec2>& pts, double spacing) {
    for (std::size_t s = 0; s + 1 < pts.size(); ++s) {
        const Vec2 a = pts[s], b = pts[s + 1];
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        const auto parts = std::max<long>(1, std::lround(len / spacing));
        for (long k = 0; k < parts; ++k) {
            const double t = double(k) / double(parts);
            out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
        }
    }
    if (!pts.empty())
        out.push_back(pts.back());
}

void appendPolygon(std::vector<Vec2>& out, const std::vector<Vec2>& verts, double spacing,
                   bool filled) {
    std::vector<Vec2> ring = verts;
    ring.push_back(verts.front());
    std::vector<Vec2> outline;
    appendPolyline(outline, ring, spacing);
    outline.pop_back(); // the closing vertex repeats the first
    out.insert(out.end(), outline.begin(), outline.end());
    if (!filled)
        return;
    double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
    for (const auto& v : verts) {
        xmin = std::min(xmin, v.x);
        ymin = std::min(ymin, v.y);
        xmax = std::max(xmax, v.x);
        ymax = std::max(ymax, v.y);
    }
    // Lattice anchored at the first vertex, so a shape placed on a wall's lattice lines up with it.
    const double ox = verts.front().x, oy = verts.front().y;
    const long i0 = static_cast<long>(std::floor((xmin - ox) / spacing));
    const long i1 = static_cast<long>(std::ceil((xmax - ox) / spacing));
    const long j0 = static_cast<long>(std::floor((ymin - oy) / spacing));
    const long j1 = static_cast<long>(std::ceil((ymax - oy) / spacing));
    for (long j = j0; j <= j1; ++j)
        for (long i = i0; i <= i1; ++i) {
            const Vec2 p{ox + double(i) * spacing, oy + double(j) * spacing};
            if (!pointInPolygon(p, verts))
                continue;
            double d = 1e300;
            for (std::size_t e = 0; e < verts.size(); ++e)
                d = std::min(d, distanceToSegment(p, verts[e], verts[(e + 1) % verts.size()]));
            if (d >= 0.5 * spacing)
                out.push_back(p);
        }
}

std::vector<std::size_t> removeDuplicates(std::vector<Vec2>& pts, double tol) {
    // Spatial hash on cells of side tol: a duplicate of a point lies in its cell or a neighbour.
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
    auto key = [](long long ix, long long iy) {
        return (static_cast<std::uint64_t>(ix) << 32) ^ static_cast<std::uint64_t>(iy & 0xffffffff);
    };
    // Cell indices held within +-2^62, so that the neighbour offsets below cannot overflow: a
    // tolerance near 1e-300 (particles.boundary_spacing = 1e-300) puts p / tol past long long.
    auto cell = [tol](double v) {
        return std::llround(std::clamp(std::floor(v / tol), -0x1p62, 0x1p62));
    };
    std::vector<Vec2> kept;
    std::vector<std::size_t> index;
    kept.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const Vec2 p = pts[i];
        const long long ix = cell(p.x);
        const long long iy = cell(p.y);
        bool dup = false;
        for (long long dx = -1; dx <= 1 && !dup; ++dx)
            for (long long dy = -1; dy <= 1 && !dup; ++dy) {
                const auto it = cells.find(key(ix + dx, iy + dy));
                if (it == cells.end())
                    continue;
                for (std::size_t k : it->second)
                    if (std::abs(p.x - kept[k].x) < tol && std::abs(p.y - kept[k].y) < tol) {
                        dup = true;
                        break;
                    }
            }
        if (!dup) {
            cells[key(ix, iy)].push_back(kept.size());
            kept.push_back(p);
            index.push_back(i);
        }
    }
    pts.swap(kept);
    return index;
}

namespace {

Vec2 rightNormal(const Vec2& a, const Vec2& b) {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len == 0)
        return {0, 0};
    return {(b.y - a.y) / len, -(b.x - a.x) / len};
}

/// Offset of a vertex between two edges with (unit) normals n1, n2.
Vec2 miter(const Vec2& n1, const Vec2& n2, double offset) {
    Vec2 m{n1.x + n2.x, n1.y + n2.y};
    const double len = std::hypot(m.x, m.y);
    if (len < 1e-12) // a reversal: fall back to the first edge's normal
        return {n1.x * offset, n1.y * offset};
    m = {m.x / len, m.y / len};
    const double c = std::max(m.x * n1.x + m.y * n1.y, 0.5); // cap the miter at 2 offset
    return {m.x * offset / c, m.y * offset / c};
}

} // namespace

std::vector<Vec2> offsetPolyline(const std::vector<Vec2>& pts, double offset) {
    const std::size_t n = pts.size();
    std::vector<Vec2> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 n1 = i > 0 ? rightNormal(pts[i - 1], pts[i]) : rightNormal(pts[0], pts[1]);
        const Vec2 n2 = i + 1 < n ? rightNormal(pts[i], pts[i + 1]) : n1;
        const Vec2 m = miter(n1, n2, offset);
        out[i] = {pts[i].x + m.x, pts[i].y + m.y};
    }
    return out;
}

std::vector<Vec2> offsetPolygon(const std::vector<Vec2>& verts, double offset) {
    double area2 = 0;
    const std::size_t n = verts.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 a = verts[i], b = verts[(i + 1) % n];
        area2 += a.x * b.y - b.x * a.y;
    }
    // Counter-clockwise: outward is the right of travel; clockwise: the left.
    const double sign = area2 > 0 ? 1.0 : -1.0;
    std::vector<Vec2> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 n1 = rightNormal(verts[(i + n - 1) % n], verts[i]);
        const Vec2 n2 = rightNormal(verts[i], verts[(i + 1) % n]);
        const Vec2 m = miter(n1, n2, sign * offset);
        out[i] = {verts[i].x + m.x, verts[i].y + m.y};
    }
    return out;
}

bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& poly) {
    bool inside = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const Vec2 a = poly[i], b = poly[j];
        if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
            inside = !inside;
    }
    return inside;
}

double distanceToSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
    const double vx = b.x - a.x, vy = b.y - a.y;
    const double len2 = vx * vx + vy * vy;
    double t = len2 > 0 ? ((p.x - a.x) * vx + (p.y - a.y) * vy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.x - (a.x + t * vx), p.y - (a.y + t * vy));
}

} // namespace sph::geometry
