#pragma once
// The indentor's measurements in a 3D punch-through (thesis section 4.2;
// scene table [indentor], docs/scenes.md; columns and fields,
// docs/output.md): its travel y_I, the volumes of rubble moving along it
// faster than given speeds (Fig. 4.5), the blocks' displacement ratio R
// since the test started (Fig. 4.4) and, for a round plate, the cone angle
// alpha_t of the displaced rubble (Fig. 4.8). The loads (F_I, F_x) are the
// driver's record-interval means; this unit says where in them to look.

#include "rubble/dem3d/model3d.h"
#include "rubble/scene/scene3d.h"

#include <cstdint>
#include <span>
#include <vector>

namespace rubble::solve {

/// The half-angle [degrees] of the smallest truncated cone that holds
/// `fraction` of the volume of the given blocks (by their centroids): the
/// cone's top is the disc of radius `radius` about `centre` in the plane
/// normal to `axis` (unit, pointing away from the platen into the rubble),
/// and it widens along `axis`. A block at radial distance d and depth s
/// along the axis needs the angle atan((d - radius) / s); 0 within the
/// radius, 90 degrees outside it at or above the disc. NaN when no block is
/// given. `centres` holds 3 values per block.
double cone_angle(std::span<const double> centres, std::span<const double> volumes,
                  const dem3d::Vec3& centre, const dem3d::Vec3& axis, double radius,
                  double fraction);

class IndentorGauge3D {
public:
  /// The scene's indentor (none when indentor.name is empty) in the model
  /// built from it.
  IndentorGauge3D(const scene::Dem3DSpec& spec, const dem3d::Model3D& model);

  bool active() const { return _plane >= 0 || _body >= 0; }
  /// The unit direction of travel.
  const dem3d::Vec3& direction() const { return _dir; }
  /// The plane that is the indentor, or -1.
  std::int32_t plane() const { return _plane; }
  /// The instrumented wall (indentor.wall), or -1.
  std::int32_t wall() const { return _wall; }
  /// The height of the indentor's lowest point (a plane's point) when the
  /// model was built [m].
  double initial_bottom() const { return _bottom0; }
  /// The indentor's displacement along its travel since the model was built
  /// (it does not move while settling) [m].
  double travel(const dem3d::Model3D& model) const;

  /// The blocks' centres at the test's start, from which R and alpha_t
  /// measure; saved in and restored from checkpoints.
  void start_test(const dem3d::Model3D& model);
  const std::vector<double>& test_centres() const { return _c0; }
  void restore_test_centres(std::vector<double> c0) { _c0 = std::move(c0); }

  /// The volume of free blocks whose centroids move along the travel faster
  /// than `speed` [m^3].
  double volume_faster(const dem3d::Model3D& model, double speed) const;
  /// R of every block: its displacement along the travel since the test
  /// started over y_I (0 while y_I is 0), into `out` (one per block).
  void displacement_ratio(const dem3d::Model3D& model, std::vector<double>& out) const;

  /// A round plate (a disc) is the indentor: alpha_t is defined.
  bool round() const { return _radius > 0; }
  /// The free blocks displaced along the travel by more than 0.1 y_I: their
  /// volume [m^3] and the cone angle holding 90% of it [degrees] (NaN when
  /// there are none).
  struct Displaced {
    double volume = 0;
    double cone_angle = 0;
  };
  Displaced displaced(const dem3d::Model3D& model);

private:
  dem3d::Vec3 point(const dem3d::Model3D& model) const;

  dem3d::Vec3 _dir{};
  std::int32_t _plane = -1, _body = -1, _wall = -1;
  dem3d::Vec3 _origin{};
  double _radius = 0;
  double _bottom0 = 0;
  std::vector<double> _c0;
  std::vector<double> _centres, _volumes; // scratch of displaced()
};

} // namespace rubble::solve
