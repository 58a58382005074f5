// compareImages / diffImage: identical, AA-level changes, real changes, size mismatch.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/media/compare.hpp"

using sph::Image;
using namespace sph::media;

namespace {

// A white image with an anti-aliased dark disc (exact-ish coverage by 4x4 supersampling).
Image disc(int w, int h, double cx, double cy, double r) {
    Image img(w, h, 3, 255);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            int inside = 0;
            for (int sy = 0; sy < 4; ++sy) {
                for (int sx = 0; sx < 4; ++sx) {
                    const double px = x + (sx + 0.5) / 4, py = y + (sy + 0.5) / 4;
                    inside += std::hypot(px - cx, py - cy) <= r;
                }
            }
            const auto v = static_cast<std::uint8_t>(255 - inside * 200 / 16);
            std::uint8_t* p = img.at(x, y);
            p[0] = v;
            p[1] = static_cast<std::uint8_t>(255 - inside * 120 / 16);
            p[2] = v;
        }
    }
    return img;
}

} // namespace

TEST(Compare, IdenticalIsZero) {
    const Image a = disc(200, 200, 100, 100, 10);
    const CompareResult r = compareImages(a, a);
    EXPECT_EQ(r.metric, 0.0);
    EXPECT_EQ(r.differing_pixels, 0);
    EXPECT_EQ(r.max_channel_diff, 0);
}

TEST(Compare, OnePixelShiftedEdgeIsInvisible) {
    const Image a = disc(200, 200, 100.3, 100.3, 10);
    const Image b = disc(200, 200, 101.3, 100.3, 10);
    const Image c = disc(200, 200, 100.8, 100.6, 10); // sub-pixel shift
    const CompareResult ab = compareImages(a, b);
    const CompareResult ac = compareImages(a, c);
    EXPECT_GT(ab.max_channel_diff, 100); // plainly different bytes...
    EXPECT_LE(ab.metric, kInvisible);    // ...but not a visible change
    EXPECT_LE(ac.metric, kInvisible);
    EXPECT_TRUE(looksSame(a, b));
}

TEST(Compare, MovedDiscIsVisible) {
    const Image a = disc(200, 200, 100, 100, 10);
    const Image b = disc(200, 200, 120, 100, 10); // moved by its own diameter
    const CompareResult r = compareImages(a, b);
    EXPECT_GT(r.metric, kInvisible);
    EXPECT_GT(r.metric, 0.005);
    EXPECT_GT(r.differing_pixels, 300);
    EXPECT_LE(r.x0, 92);
    EXPECT_GE(r.x1, 128);
    EXPECT_FALSE(looksSame(a, b));
}

TEST(Compare, ColourChangeIsVisible) {
    Image a = disc(100, 100, 50, 50, 15);
    Image b = a;
    for (std::size_t i = 0; i < b.pixels.size(); i += 3) {
        if (b.pixels[i] < 100) {
            b.pixels[i] = 220; // recolour the disc's core
        }
    }
    EXPECT_GT(compareImages(a, b).metric, kInvisible);
}

TEST(Compare, SizeOrChannelMismatchIsOne) {
    const Image a(10, 10, 3, 0);
    const Image b(10, 11, 3, 0);
    const Image c(10, 10, 4, 0);
    EXPECT_EQ(compareImages(a, b).metric, 1.0);
    EXPECT_EQ(compareImages(a, c).metric, 1.0);
    EXPECT_FALSE(compareImages(a, b).same_size);
}

TEST(Compare, SmallNoiseIgnored) {
    Image a = disc(64, 64, 32, 32, 12);
    Image b = a;
    for (std::size_t i = 0; i < b.pixels.size(); ++i) {
        b.pixels[i] =
            static_cast<std::uint8_t>(std::min(255, b.pixels[i] + static_cast<int>(i % 7)));
    }
    EXPECT_EQ(compareImages(a, b).metric, 0.0);
}

TEST(Compare, DiffImageMarksChangesInRed) {
    const Image a = disc(200, 200, 100, 100, 10);
    const Image b = disc(200, 200, 150, 100, 10);
    const Image d = diffImage(a, b);
    ASSERT_EQ(d.width, 200);
    ASSERT_EQ(d.channels, 3);
    const std::uint8_t* at_a = d.at(100, 100);
    EXPECT_EQ(at_a[0], 255);
    EXPECT_EQ(at_a[1], 0);
    const std::uint8_t* far = d.at(10, 10);
    EXPECT_EQ(far[0], far[1]); // grey
    EXPECT_GE(far[0], 150);
}
