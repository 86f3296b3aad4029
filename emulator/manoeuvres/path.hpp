#pragma once
// Reference paths for the path-following driver, in the earth frame of the model's pose outputs
// (x forward at reset, y to the left, heading 0 along x). A path is parametrised by its arc length
// (station) s; the driver asks for the point a preview distance ahead of where it is.

#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

namespace hilemu::emulator::manoeuvres {

// What a path's project_with_memory() keeps between the calls of one caller (see PolylinePath): opaque
// to the caller, who starts with a default one and passes the same one at each call on the same path.
struct ProjectionMemory {
  static constexpr std::size_t near_capacity = 9;
  bool valid = false;
  double x = 0.0;          // m, the point it was made at ...
  double y = 0.0;          // m
  double hint = 0.0;       // m, ... with this hint
  double clearance = 0.0;  // m, no segment of the cover outside [near_begin, near_end) is nearer to (x, y)
  std::size_t near_begin = 0;
  std::size_t near_end = 0;                        // at most near_capacity after near_begin
  double last_x = 0.0;                             // m, the point of the last call
  double last_y = 0.0;                             // m
  std::size_t last = 0;                            // segment of its answer
  std::array<double, near_capacity> near_bound{};  // m, each near segment no nearer to the last point
};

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
  // project() for a caller whose point moves a little from call to call (the path follower, each
  // step), with a memory of its own: the same answer to the bit, which a path may find cheaper from
  // what it learnt at an earlier call.
  virtual double project_with_memory(double x, double y, double hint, double& lateral_offset,
                                     ProjectionMemory& memory) const {
    memory.valid = false;
    return project(x, y, hint, lateral_offset);
  }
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
  // The nearest point moves along with the caller's. The memory holds the segments near an answer
  // (four either side) and a clearance: no other segment of a window 10 m wider than project()'s
  // either way is nearer to the point where the memory was made. A point that has moved by d since is
  // nearer to one of the near segments than to any other when its best distance among them is below
  // clearance - d (a distance to a segment changes at most as fast as the point moves): then only
  // those are tested, and of them only the ones whose bound (their distance at an earlier call, less
  // the way moved since) is not above the best so far. Otherwise project()'s search runs and the
  // memory is made again there. The answer is project()'s to the bit (path_projection_test.cpp).
  double project_with_memory(double x, double y, double hint, double& lateral_offset,
                             ProjectionMemory& memory) const override;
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
  // scan() over the chunks of [begin, end), the chunk of segment `first` first.
  void search(std::size_t begin, std::size_t end, std::size_t first, double x, double y, double margin,
              Candidate& best) const;
  // The segments [begin, end) of project()'s window from station `from` to `to` (the whole path when
  // it holds none).
  void window(double from, double to, std::size_t& begin, std::size_t& end) const;
  Candidate nearest_in_window(double x, double y, double hint) const;
  double margin(double x, double y) const;
  double station_and_offset(const Candidate& best, double x, double y, double& lateral_offset) const;
  void remember(const Candidate& best, double x, double y, double hint, ProjectionMemory& memory) const;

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
