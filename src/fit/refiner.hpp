#pragma once
// Refinement of a shape from its inliers, apart from the models and from
// RANSAC: total least squares for the plane (exact), Levenberg-Marquardt
// (fit/least_squares.hpp, analytic Jacobians) on orthogonal distances for
// the sphere, the cylinder and the cone. Nothing here touches the heap.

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
    // bounds the residual evaluations (each iteration makes one or more).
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
