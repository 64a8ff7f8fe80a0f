// One view's round objects located in its camera (eqs. 27-29): each circle's
// two candidates (CirclePoseFromConic), each sphere's centre
// (SpherePositionFromConic); and, when the view's objects fix it, the
// camera pose, choosing for every circle the candidate (and normal sign)
// that agrees with the others in one rigid motion of the known landmark
// (a weighted Kabsch fit of the centres and normals).
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_VIEWS_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_VIEWS_H_

#include <optional>
#include <vector>

#include "estimation/closed_form/circle_pose.h"
#include "estimation/dataset/dataset.h"
#include "geometry/camera.h"
#include "geometry/rigid3.h"

namespace activecal {

// A circle normal's misfit weighs like this many metres of centre offset
// per radian (the pose fits here and the station choice of
// chain_closed_form.cc alike).
inline constexpr double kCircleNormalWeightM = 0.1;

struct LocatedRoundObject {
  ConicObservation::Kind kind = ConicObservation::Kind::kCircle;
  int id = 0;
  std::vector<CircleCandidate> candidates;  // circles: one or two
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  // After LocateRoundObjects chose: the centre and (circles) the normal in
  // the camera frame, the normal's sign matching the landmark's normal.
  bool chosen = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// One way the view's circle candidates fit one rigid motion. Coplanar
// circles leave a true ambiguity in one view: turning the landmark half a
// turn about the line through two centres maps each circle onto itself, so
// both poses image every circle identically (the paper's two-view
// disambiguation, eq. 30, resolves it with the arm's relative motion:
// ResolveRoundAmbiguity in chain_closed_form.cc).
struct RoundPoseAlternative {
  Rigid3d camera_from_landmark;
  double score_m = 0.0;  // centres' and weighted normals' misfit
  double fit_rms_m = 0.0;
  // Per circle object (index into `objects`): its centre and normal then.
  std::vector<int> object_index;
  std::vector<Eigen::Vector3d> centers, normals;
};

struct RoundObjectsInView {
  std::vector<LocatedRoundObject> objects;
  std::optional<Rigid3d> camera_from_landmark;  // when the objects fix it
  double fit_rms_m = 0.0;                       // of the centres at that pose
  // The distinct poses, best first (the first is the one applied); more
  // than one where the view alone cannot choose.
  std::vector<RoundPoseAlternative> alternatives;
};

// Makes alternative `a` the view's pose and the circles' choice.
void ApplyRoundAlternative(int a, RoundObjectsInView* view);

// `camera` gives K and undistorts the edge points.
RoundObjectsInView LocateRoundObjects(const Observation& observation, const LandmarkSection& landmark,
                                      const Camera& camera);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_CONIC_VIEWS_H_
