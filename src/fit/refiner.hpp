#pragma once
// Refinement of a shape from its inliers, apart from the models and from
// RANSAC: total least squares for the plane (exact), Levenberg-Marquardt
// (Eigen's unsupported module, analytic Jacobians) on orthogonal distances
// for the sphere, the cylinder and the cone.
//
// Allocation: the LM objects and their functors live here, built once, and
// are reused. Eigen's LM cannot run without the heap, though: its work
// vectors are Dynamic by design (LevenbergMarquardt::FVectorType), it
// builds a new QR of the m x n Jacobian every iteration, and lmpar2 makes
// its own Dynamic copies; all through std::malloc. Everything else in fit/
// allocates nothing. Capping the points per refinement (Fitter) bounds the
// size of those blocks; docs/fitting.md gives the measured counts.

#include <cstdint>
#include <memory>
#include <span>

#include "fit/cone.hpp"
#include "fit/cylinder.hpp"
#include "fit/plane.hpp"
#include "fit/point_span.hpp"
#include "fit/sphere.hpp"

namespace binlight::fit {

struct RefineReport {
    bool ok = false;  // false: too few points, or the solver gave up; the shape is unchanged
    int iterations = 0;
};

class Refiner {
public:
    Refiner();
    ~Refiner();
    Refiner(const Refiner&) = delete;
    Refiner& operator=(const Refiner&) = delete;

    // Each refines `shape` in place from points[indices]; `max_evaluations`
    // bounds LM's residual evaluations (each iteration makes one or more).
    RefineReport refine(const PlaneModel& model, PointSpan points, std::span<const std::uint32_t> indices, Plane& shape,
                        int max_evaluations);
    RefineReport refine(const SphereModel& model, PointSpan points, std::span<const std::uint32_t> indices,
                        Sphere& shape, int max_evaluations);
    // Axis rotated by a 2-parameter update in a frame fixed at the start
    // (see refiner.cpp for why), the axis point moved in the plane normal
    // to the starting axis, and the radius.
    RefineReport refine(const CylinderModel& model, PointSpan points, std::span<const std::uint32_t> indices,
                        Cylinder& shape, int max_evaluations);
    RefineReport refine(const ConeModel& model, PointSpan points, std::span<const std::uint32_t> indices, Cone& shape,
                        int max_evaluations);

private:
    struct Solvers;
    std::unique_ptr<Solvers> solvers_;
};

}  // namespace binlight::fit
