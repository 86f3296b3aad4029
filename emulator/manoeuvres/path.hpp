#pragma once
// Reference paths for the path-following driver, in the earth frame of the model's pose outputs
// (x forward at reset, y to the left, heading 0 along x). A path is parametrised by its arc length
// (station) s; the driver asks for the point a preview distance ahead of where it is.

#include <functional>
#include <memory>
#include <vector>

namespace hilemu::emulator::manoeuvres {

struct PathPoint {
  double x = 0.0;          // m
  double y = 0.0;          // m
  double heading = 0.0;    // rad
  double curvature = 0.0;  // 1/m, positive turning left
};

class Path {
 public:
  virtual ~Path() = default;
  // The point at station `s` (clamped to the path; a closed path repeats).
  virtual PathPoint point_at(double s) const = 0;
  // point_at(s).heading alone (the path follower's heading error).
  virtual double heading_at(double s) const = 0;
  // The mean of point_at(s).curvature over `samples` (>= 2) stations evenly spread from `from` to
  // `from + length` (length >= 0), summed in that order: the curvature of the road ahead that the
  // driver's feed-forward reads each step, without the rest of each point.
  virtual double mean_curvature(double from, double length, int samples) const = 0;
  // Station of the point of the path nearest to (x, y), searched near `hint` (the previous answer), so
  // self-approaching paths (circles, slaloms) stay unambiguous. `lateral_offset` receives the signed
  // distance of (x, y) from the path, positive to the left of it.
  virtual double project(double x, double y, double hint, double& lateral_offset) const = 0;
  virtual double length() const = 0;  // m; infinite for a closed path driven lap after lap
};

// A path sampled every `spacing` metres: straight segments between samples, curvature from the
// samples by finite differences.
class PolylinePath final : public Path {
 public:
  // Samples y = lateral(x) from x = 0 to x = length. Throws std::invalid_argument for length <= 0.
  static std::shared_ptr<PolylinePath> from_lateral_profile(const std::function<double(double)>& lateral, double length,
                                                            double spacing = 0.25);
  explicit PolylinePath(std::vector<PathPoint> points);

  PathPoint point_at(double s) const override;
  double heading_at(double s) const override;
  double mean_curvature(double from, double length, int samples) const override;
  double project(double x, double y, double hint, double& lateral_offset) const override;
  double length() const override { return stations_.back(); }

 private:
  // The point of segment i (from point i to i + 1) nearest to (x, y), as its parameter t.
  struct Candidate {
    double distance = 0.0;
    std::size_t segment = 0;
    double t = 0.0;
  };
  Candidate nearest_on_segment(std::size_t i, double x, double y) const;
  static bool better(const Candidate& a, const Candidate& b);  // nearer, or as near and first
  // Improves `best` with the segments [begin, end) that may be nearer (see path.cpp).
  void scan(std::size_t begin, std::size_t end, double x, double y, double margin, Candidate& best) const;

  // Segments [k * chunk_segments, (k + 1) * chunk_segments) lie in discs_[k]: project() passes over a
  // chunk further than the best point found with one distance.
  static constexpr std::size_t chunk_segments = 32;
  struct Disc {
    double x = 0.0;
    double y = 0.0;
    double radius = 0.0;
  };

  std::vector<PathPoint> points_;
  std::vector<double> stations_;
  std::vector<double> turns_;  // heading change along segment i, within +-pi
  std::vector<Disc> discs_;
};

// A circle of `radius` metres entered at the origin with heading 0, turning left for a positive radius
// and right for a negative one, driven for ever.
class CirclePath final : public Path {
 public:
  explicit CirclePath(double radius);
  PathPoint point_at(double s) const override;
  double heading_at(double s) const override { return s / radius_; }
  double mean_curvature(double from, double length, int samples) const override;
  double project(double x, double y, double hint, double& lateral_offset) const override;
  double length() const override;
  double radius() const { return radius_; }

 private:
  double radius_;
};

// ISO 3888-1 double lane change (sections 15, 30, 25, 25, 15, 15 m + run-out), centreline shifted by
// `offset` metres to the left in section 3 with half-cosine transitions over sections 2 and 4: the
// smooth shape with the lowest peak curvature for the displacement (its curvature steps at the ends
// are smoothed by the driver's look-ahead).
struct DoubleLaneChangeTrack {
  double approach = 0.0;  // m of straight before section 1 begins
  double offset = 3.5;    // m, lateral offset of the lane-3 centreline
  double run_out = 30.0;  // m of straight after section 6
  // Section boundaries along x, from the start of section 1 (ISO 3888-1 Table 1).
  static constexpr double section_length[6] = {15.0, 30.0, 25.0, 25.0, 15.0, 15.0};
  double total_length() const;
  double lateral(double x) const;           // centreline y(x)
  double section_start(int section) const;  // x at the start of section 1..6
};

// Sine slalom through cones `spacing` metres apart: y = amplitude*sin(pi*(x - approach)/spacing) over
// `cones` half-waves, straight before and after.
struct SlalomTrack {
  double approach = 30.0;  // m
  double spacing = 20.0;   // m between cones
  double amplitude = 3.0;  // m, peak lateral offset of the path
  int cones = 8;
  double run_out = 30.0;  // m
  double total_length() const;
  double lateral(double x) const;
};

}  // namespace hilemu::emulator::manoeuvres
