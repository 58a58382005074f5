#include "sph/media/resize.hpp"

#include "sph/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace sph::media {
namespace {

/// For each output index along one axis: the input indices it covers and their weights.
struct Taps {
    std::vector<int> first, count;
    std::vector<double> weight; ///< flattened, count[i] entries from offset[i]
    std::vector<int> offset;
};

Taps taps(int in, int out) {
    Taps t;
    const double scale = double(in) / double(out);
    for (int o = 0; o < out; ++o) {
        const double a = o * scale, b = (o + 1) * scale;
        const int i0 = static_cast<int>(std::floor(a));
        const int i1 = std::min(in, static_cast<int>(std::ceil(b)));
        t.first.push_back(i0);
        t.count.push_back(i1 - i0);
        t.offset.push_back(static_cast<int>(t.weight.size()));
        for (int i = i0; i < i1; ++i)
            t.weight.push_back((std::min(b, double(i + 1)) - std::max(a, double(i))) / scale);
    }
    return t;
}

} // namespace

Image resizeArea(const Image& src, int width, int height) {
    if (width <= 0 || height <= 0)
        throw InputError("resize: target size must be positive (got " + std::to_string(width) +
                         "x" + std::to_string(height) + ")");
    if (src.empty())
        throw InputError("resize: empty source image");
    const int c = src.channels;
    const Taps tx = taps(src.width, width), ty = taps(src.height, height);
    // Horizontal pass into doubles, then vertical pass with rounding.
    std::vector<double> tmp(static_cast<std::size_t>(width) * src.height * c);
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < width; ++x)
            for (int ch = 0; ch < c; ++ch) {
                double acc = 0;
                for (int k = 0; k < tx.count[x]; ++k)
                    acc += tx.weight[tx.offset[x] + k] * src.at(tx.first[x] + k, y)[ch];
                tmp[(static_cast<std::size_t>(y) * width + x) * c + ch] = acc;
            }
    Image out(width, height, c);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int ch = 0; ch < c; ++ch) {
                double acc = 0;
                for (int k = 0; k < ty.count[y]; ++k)
                    acc += ty.weight[ty.offset[y] + k] *
                           tmp[(static_cast<std::size_t>(ty.first[y] + k) * width + x) * c + ch];
                out.at(x, y)[ch] =
                    static_cast<std::uint8_t>(std::clamp(std::lround(acc), 0L, 255L));
            }
    return out;
}

Size shrunkSize(int w, int h, int width) {
    if (w <= width)
        return {w, h};
    int height = static_cast<int>(std::lround(double(h) * width / w));
    height = std::max(2, height + (height % 2));
    return {width, height};
}

Image shrinkToWidth(const Image& src, int width) {
    const Size s = shrunkSize(src.width, src.height, width);
    if (s.width == src.width && s.height == src.height)
        return src;
    return resizeArea(src, s.width, s.height);
}

} // namespace sph::media
