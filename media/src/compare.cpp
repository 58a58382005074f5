// Neighbourhood-range image comparison (see compare.hpp for the definition of the metric).
#include "sph/media/compare.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace sph::media {

namespace {

bool sameShape(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           a.pixels.size() == b.pixels.size();
}

// Marks in `flags` every pixel of `a` whose value is outside the range of `b` around it.
// Box-filtered copy (per channel mean over a (2r+1)^2 window, clipped at the border), as ints.
std::vector<int> boxMean(const Image& img, int r) {
    const int w = img.width, h = img.height, ch = img.channels;
    std::vector<int> out(img.pixels.size());
    // Summed-area table with a zero row/column.
    std::vector<long long> sat(static_cast<std::size_t>(w + 1) * (h + 1) * ch, 0);
    auto S = [&](int x, int y, int c) -> long long& {
        return sat[(static_cast<std::size_t>(y) * (w + 1) + x) * ch + c];
    };
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < ch; ++c) {
                S(x + 1, y + 1, c) = img.at(x, y)[c] + S(x, y + 1, c) + S(x + 1, y, c) - S(x, y, c);
            }
        }
    }
    for (int y = 0; y < h; ++y) {
        const int y0 = std::max(0, y - r), y1 = std::min(h, y + r + 1);
        for (int x = 0; x < w; ++x) {
            const int x0 = std::max(0, x - r), x1 = std::min(w, x + r + 1);
            const long long n = static_cast<long long>(x1 - x0) * (y1 - y0);
            for (int c = 0; c < ch; ++c) {
                const long long sum = S(x1, y1, c) - S(x0, y1, c) - S(x1, y0, c) + S(x0, y0, c);
                out[(static_cast<std::size_t>(y) * w + x) * ch + c] =
                    static_cast<int>((sum + n / 2) / n);
            }
        }
    }
    return out;
}

void markUnexplained(const Image& a, const Image& b, const CompareOptions& opt,
                     std::vector<std::uint8_t>& flags) {
    const int w = a.width, h = a.height, ch = a.channels, r = std::max(0, opt.radius);
    const int t = std::clamp(opt.channel_threshold, 0, 255);
    for (int y = 0; y < h; ++y) {
        const int ya = std::max(0, y - r), yb = std::min(h - 1, y + r);
        for (int x = 0; x < w; ++x) {
            const std::size_t idx = static_cast<std::size_t>(y) * w + x;
            if (flags[idx]) {
                continue;
            }
            const std::uint8_t* pa = a.at(x, y);
            const std::uint8_t* pb = b.at(x, y);
            bool equal = true;
            for (int c = 0; c < ch; ++c) {
                equal = equal && std::abs(pa[c] - pb[c]) <= t;
            }
            if (equal) {
                continue; // fast path: already within tolerance of the same position
            }
            const int xa = std::max(0, x - r), xb = std::min(w - 1, x + r);
            for (int c = 0; c < ch; ++c) {
                int lo = 255, hi = 0;
                for (int qy = ya; qy <= yb; ++qy) {
                    for (int qx = xa; qx <= xb; ++qx) {
                        const int v = b.at(qx, qy)[c];
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                }
                if (pa[c] < lo - t || pa[c] > hi + t) {
                    flags[idx] = 1;
                    break;
                }
            }
        }
    }
}

std::vector<std::uint8_t> differingMask(const Image& a, const Image& b, const CompareOptions& o) {
    std::vector<std::uint8_t> flags(static_cast<std::size_t>(a.width) * a.height, 0);
    markUnexplained(a, b, o, flags);
    markUnexplained(b, a, o, flags);
    if (o.mean_radius > 0) {
        // Second chance: a pixel whose neighbourhood mean is unchanged is resampling, not a
        // change (sub-pixel shifts of patterns finer than the range test can follow).
        const auto ma = boxMean(a, o.mean_radius), mb = boxMean(b, o.mean_radius);
        const int t = std::clamp(o.channel_threshold, 0, 255);
        const int ch = a.channels;
        for (std::size_t i = 0; i < flags.size(); ++i) {
            if (!flags[i]) {
                continue;
            }
            bool close = true;
            for (int c = 0; c < ch; ++c) {
                close = close && std::abs(ma[i * ch + c] - mb[i * ch + c]) <= t;
            }
            if (close) {
                flags[i] = 0;
            }
        }
    }
    return flags;
}

} // namespace

CompareResult compareImages(const Image& a, const Image& b, const CompareOptions& opt) {
    CompareResult res;
    if (!sameShape(a, b)) {
        res.metric = 1;
        res.differing_pixels = -1;
        res.same_size = false;
        res.max_channel_diff = 255;
        res.mean_abs_diff = 255;
        return res;
    }
    if (a.pixels.empty()) {
        return res;
    }
    long long total = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        const int d = std::abs(a.pixels[i] - b.pixels[i]);
        total += d;
        res.max_channel_diff = std::max(res.max_channel_diff, d);
    }
    res.mean_abs_diff = static_cast<double>(total) / static_cast<double>(a.pixels.size());
    if (res.max_channel_diff == 0) {
        return res;
    }
    const auto flags = differingMask(a, b, opt);
    res.x0 = a.width;
    res.y0 = a.height;
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            if (flags[static_cast<std::size_t>(y) * a.width + x]) {
                ++res.differing_pixels;
                res.x0 = std::min(res.x0, x);
                res.y0 = std::min(res.y0, y);
                res.x1 = std::max(res.x1, x + 1);
                res.y1 = std::max(res.y1, y + 1);
            }
        }
    }
    if (res.differing_pixels == 0) {
        res.x0 = res.y0 = 0;
    }
    res.metric = static_cast<double>(res.differing_pixels) /
                 (static_cast<double>(a.width) * static_cast<double>(a.height));
    return res;
}

bool looksSame(const Image& a, const Image& b, const CompareOptions& opt) {
    return compareImages(a, b, opt).metric <= kInvisible;
}

Image diffImage(const Image& a, const Image& b, const CompareOptions& opt) {
    Image out(a.width, a.height, 3, 0);
    if (!sameShape(a, b)) {
        for (std::size_t i = 0; i + 2 < out.pixels.size(); i += 3) {
            out.pixels[i] = 255;
        }
        return out;
    }
    const auto flags = differingMask(a, b, opt);
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            std::uint8_t* o = out.at(x, y);
            if (flags[static_cast<std::size_t>(y) * a.width + x]) {
                o[0] = 255;
                o[1] = 0;
                o[2] = 0;
                continue;
            }
            const std::uint8_t* p = a.at(x, y);
            const int lum = a.channels >= 3 ? (54 * p[0] + 183 * p[1] + 19 * p[2]) / 256 : p[0];
            const auto g = static_cast<std::uint8_t>(150 + lum * 105 / 255); // faded: 150..255
            o[0] = o[1] = o[2] = g;
        }
    }
    return out;
}

} // namespace sph::media
