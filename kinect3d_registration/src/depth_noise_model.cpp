#include "kinect3d_registration/depth_noise_model.h"

#include <algorithm>
#include <cmath>

#include "kinect3d_capture/error.h"

namespace kinect3d {

DepthNoiseModel DepthNoiseModel::kinect1() { return DepthNoiseModel{}; }

DepthNoiseModel DepthNoiseModel::kinect2() {
  DepthNoiseModel m;
  m.c0 = 1.5e-3;
  m.c1 = -0.5e-3;
  m.c2 = 0.3e-3;
  m.quantisation = 0.0;
  return m;
}

DepthNoiseModel DepthNoiseModel::fromName(const std::string& sensor) {
  if (sensor == "kinect1") return kinect1();
  if (sensor == "kinect2") return kinect2();
  throw InputError("unknown sensor noise model '" + sensor + "' (expected kinect1 or kinect2)");
}

double DepthNoiseModel::axialSigma(double z) const { return std::max(1e-5, c0 + c1 * z + c2 * z * z); }

double DepthNoiseModel::pointSigma(double z, double focal_px, double incidence, double localisation_scale) const {
  const double axial = axialSigma(z);
  const double step = quantisation * z * z;
  const double lateral = focal_px > 0 ? z * std::max(1.0, localisation_scale) * pixel_sigma / focal_px : 0.0;
  const double c = std::clamp(incidence, min_incidence, 1.0);
  return std::sqrt(axial * axial + step * step / 12.0 + lateral * lateral * (1.0 + 1.0 / (c * c)));
}

double DepthNoiseModel::pairSigma(double z_source, double z_target, double focal_px, double incidence_source,
                                  double incidence_target, double localisation_source,
                                  double localisation_target) const {
  const double a = pointSigma(z_source, focal_px, incidence_source, localisation_source),
               b = pointSigma(z_target, focal_px, incidence_target, localisation_target);
  return std::sqrt(a * a + b * b);
}

}  // namespace kinect3d
