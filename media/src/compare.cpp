// Neighbourhood-range image comparison (see compare.hpp for the definition of the metric).
#include "sph/media/compare.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace sph::media {

namespace {

bool sameShape(const Image& a, const Image& b) {
    // 1..4 channels (grey to RGBA): the window means are kept in fixed arrays of 4.
    return a.width == b.width && a.height == b.height && a.channels == b.channels &&
           a.channels >= 1 && a.channels <= 4 && a.pixels.size() == b.pixels.size();
}

// Per-channel mean of `img` over the (2r+1)^2 window around (x, y), clipped at the border, rounded
// to the nearest integer. Computed only where the range test flagged a pixel, so the comparison
// needs no per-pixel buffers beyond the mask.
void windowMean(const Image& img, int x, int y, int r, int* out) {
    const int x0 = std::max(0, x - r), x1 = std::min(img.width, x + r + 1);
    const int y0 = std::max(0, y - r), y1 = std::min(img.height, y + r + 1);
    const long long n = static_cast<long long>(x1 - x0) * (y1 - y0);
    for (int c = 0; c < img.channels; ++c) {
        long long sum = 0;
        for (int qy = y0; qy < y1; ++qy)
            for (int qx = x0; qx < x1; ++qx)
                sum += img.at(qx, qy)[c];
        out[c] = static_cast<int>((sum + n / 2) / n);
    }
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
        const int t = std::clamp(o.channel_threshold, 0, 255);
        const int ch = a.channels;
        int ma[4], mb[4];
        for (int y = 0; y < a.height; ++y) {
            for (int x = 0; x < a.width; ++x) {
                std::uint8_t& f = flags[static_cast<std::size_t>(y) * a.width + x];
                if (!f)
                    continue;
                windowMean(a, x, y, o.mean_radius, ma);
                windowMean(b, x, y, o.mean_radius, mb);
                bool close = true;
                for (int c = 0; c < ch; ++c)
                    close = close && std::abs(ma[c] - mb[c]) <= t;
                if (close)
                    f = 0;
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

Image onWhite(const Image& img) {
    if (img.channels != 4)
        return img;
    Image out(img.width, img.height, 3);
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = img.pixels.data() + 4 * i;
        const int alpha = p[3];
        for (int c = 0; c < 3; ++c)
            out.pixels[3 * i + c] =
                static_cast<std::uint8_t>((p[c] * alpha + 255 * (255 - alpha) + 127) / 255);
    }
    return out;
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
