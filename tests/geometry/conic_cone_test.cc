// The templated cone / image-conic helpers of geometry/conic.h agree with
// ImageConicOfCircle / ImageConicOfSphere and Conic::SampsonDistance.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "geometry/conic.h"

namespace activecal {
namespace {

constexpr double kAgreementTolerance = 1e-12;

TEST(ConicCone, TemplatesMatchImageConics) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d k;
  k << 700.0, 0.0, 310.0, 0.0, 720.0, 250.0, 0.0, 0.0, 1.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d c(0.3 * u(rng), 0.3 * u(rng), 2.0 + u(rng));
    const Eigen::Vector3d n = Eigen::Vector3d(u(rng), u(rng), -1.5).normalized();
    const double r = 0.1 + 0.05 * u(rng);
    const auto expected = ImageConicOfCircle(k, c, n, r);
    ASSERT_TRUE(expected);
    const Eigen::Matrix3d q = ConeToImageConic<double>(CircleConeMatrix<double>(c, n, r), k(0, 0),
                                                       k(1, 1), k(0, 2), k(1, 2));
    EXPECT_LT(ConicDistance(Conic::FromMatrix(q), *expected), kAgreementTolerance);
    // Negative inside: the image of the centre.
    const Eigen::Vector3d x = k * c;
    EXPECT_LT(SampsonDistanceOfMatrix<double>(q, x.x() / x.z(), x.y() / x.z()), 0.0);
    // Sampson distances agree with the Conic's.
    const Eigen::Vector2d p(320.0 + 50.0 * u(rng), 240.0 + 50.0 * u(rng));
    EXPECT_NEAR(std::abs(SampsonDistanceOfMatrix<double>(q, p.x(), p.y())),
                expected->SampsonDistance(p), 1e-9);

    const auto sphere = ImageConicOfSphere(k, c, r);
    ASSERT_TRUE(sphere);
    const Eigen::Matrix3d qs = ConeToImageConic<double>(SphereConeMatrix<double>(c, r), k(0, 0),
                                                        k(1, 1), k(0, 2), k(1, 2));
    EXPECT_LT(ConicDistance(Conic::FromMatrix(qs), *sphere), kAgreementTolerance);
  }
}

}  // namespace
}  // namespace activecal
