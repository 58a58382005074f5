// Area-averaging resize (reference: the mean of the covered input pixels, worked by hand).
#include "sph/error.hpp"
#include "sph/media/resize.hpp"

#include <gtest/gtest.h>

namespace {

TEST(Resize, HalvingAveragesBlocks) {
    sph::Image img(4, 2, 3, 0);
    // Left 2x2 block: 0, 100, 200, 100 -> mean 100; right block all 255.
    img.at(0, 0)[0] = 0;
    img.at(1, 0)[0] = 100;
    img.at(0, 1)[0] = 200;
    img.at(1, 1)[0] = 100;
    for (int y = 0; y < 2; ++y)
        for (int x = 2; x < 4; ++x)
            img.at(x, y)[0] = 255;
    const auto out = sph::media::resizeArea(img, 2, 1);
    EXPECT_EQ(out.at(0, 0)[0], 100);
    EXPECT_EQ(out.at(1, 0)[0], 255);
    EXPECT_EQ(out.at(0, 0)[1], 0);
}

TEST(Resize, UniformStaysUniformAtAnyRatio) {
    const sph::Image img(1280, 720, 3, 77);
    const auto out = sph::media::shrinkToWidth(img, 640);
    EXPECT_EQ(out.width, 640);
    EXPECT_EQ(out.height, 360);
    for (auto v : out.pixels)
        ASSERT_EQ(v, 77);
    const auto odd = sph::media::resizeArea(img, 333, 211);
    for (auto v : odd.pixels)
        ASSERT_EQ(v, 77);
}

TEST(Resize, SizesAndErrors) {
    const auto s = sph::media::shrunkSize(1000, 501, 640);
    EXPECT_EQ(s.width, 640);
    EXPECT_EQ(s.height % 2, 0);
    const auto same = sph::media::shrunkSize(400, 300, 640);
    EXPECT_EQ(same.width, 400);
    EXPECT_EQ(same.height, 300);
    EXPECT_THROW(sph::media::resizeArea(sph::Image(4, 4), 0, 2), sph::InputError);
}

} // namespace
