#include "pick/pick_planner.hpp"

#include <algorithm>
#include <cmath>

namespace binlight::pick {
namespace {

constexpr int kMaxGridSide = 256;

// A side grasp of a part whose pose is not fixed along its axis, placed at
// the middle of the stretch the camera saw: safe when every height of its
// z_range lies on a section of the seen radius (so the stretch is that
// section, whichever way the part lies) and the stretch is long enough for
// the cup or the fingers.
bool on_seen_stretch(const Detection& d, const PartModel& part, const GraspModel& grasp, const GripperModel& gripper) {
    if (d.seen_half_mm <= 0.0 || grasp.region != GraspRegion::side) {
        return false;
    }
    for (const double z : {grasp.z_min, 0.5 * (grasp.z_min + grasp.z_max), grasp.z_max}) {
        const std::optional<SideProfile> profile = side_profile(part.shape, z);
        if (!profile || profile->slope_rad != 0.0 || !part.dimension_matches(profile->radius, d.seen_radius_mm)) {
            return false;
        }
    }
    const double reach =
        gripper.kind == GripperKind::suction ? gripper.suction.cup_radius_mm : 0.5 * gripper.parallel.finger_width_mm;
    return d.seen_half_mm >= reach + part.tolerance_mm;
}

// A rotation taking unit vector `from` onto unit vector `to`.
Eigen::Matrix3d rotation_onto(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

Eigen::Isometry3d turned(const Eigen::Isometry3d& pose, const Eigen::Vector3d& axis, double angle) {
    Eigen::Isometry3d out = pose;
    out.linear() = pose.linear() * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    return out;
}

}  // namespace

const char* reject_reason_name(RejectReason reason) {
    switch (reason) {
    case RejectReason::none:
        return "none";
    case RejectReason::incomplete:
        return "incomplete";
    case RejectReason::reach:
        return "reach";
    case RejectReason::collision_bin:
        return "collision_bin";
    case RejectReason::collision_part:
        return "collision_part";
    case RejectReason::collision_cloud:
        return "collision_cloud";
    }
    return "none";
}

PickPlanner::PickPlanner(const PartLibrary& parts, const GripperLibrary& grippers, std::size_t max_points,
                         const PickParams& params)
    : parts_(parts),
      grippers_(grippers),
      params_(params),
      picks_(static_cast<std::size_t>(params.max_candidates)),
      rejected_(static_cast<std::size_t>(params.max_candidates)),
      used_(static_cast<std::size_t>(params.max_candidates)),
      near_points_(max_points),
      cell_start_(static_cast<std::size_t>(kMaxGridSide * kMaxGridSide + 1)),
      cell_fill_(static_cast<std::size_t>(kMaxGridSide * kMaxGridSide)),
      cell_points_(max_points) {
    others_.reserve(static_cast<std::size_t>(params.max_candidates));
}

void PickPlanner::index_cloud(const cloud::OrganisedCloud& cloud) {
    double lo_x = std::numeric_limits<double>::infinity();
    double lo_y = lo_x;
    double hi_x = -lo_x;
    double hi_y = -lo_x;
    for (const cloud::Point3f& p : cloud.points) {
        if (p.valid()) {
            lo_x = std::min<double>(lo_x, p.x);
            hi_x = std::max<double>(hi_x, p.x);
            lo_y = std::min<double>(lo_y, p.y);
            hi_y = std::max<double>(hi_y, p.y);
        }
    }
    if (!(lo_x <= hi_x)) {
        grid_x_ = 0;
        grid_y_ = 0;
        return;
    }
    cell_mm_ = std::max({10.0, (hi_x - lo_x) / (kMaxGridSide - 1), (hi_y - lo_y) / (kMaxGridSide - 1)});
    grid_origin_ = {lo_x, lo_y};
    grid_x_ = static_cast<int>((hi_x - lo_x) / cell_mm_) + 1;
    grid_y_ = static_cast<int>((hi_y - lo_y) / cell_mm_) + 1;
    const auto cell_of = [&](const cloud::Point3f& p) {
        const int cx = static_cast<int>((p.x - grid_origin_.x()) / cell_mm_);
        const int cy = static_cast<int>((p.y - grid_origin_.y()) / cell_mm_);
        return std::clamp(cy, 0, grid_y_ - 1) * grid_x_ + std::clamp(cx, 0, grid_x_ - 1);
    };
    const std::size_t cells = static_cast<std::size_t>(grid_x_) * grid_y_;
    std::fill(cell_start_.begin(), cell_start_.begin() + static_cast<std::ptrdiff_t>(cells) + 1, 0);
    for (const cloud::Point3f& p : cloud.points) {
        if (p.valid()) {
            ++cell_start_[static_cast<std::size_t>(cell_of(p)) + 1];
        }
    }
    for (std::size_t c = 0; c < cells; ++c) {
        cell_start_[c + 1] += cell_start_[c];
    }
    std::copy(cell_start_.begin(), cell_start_.begin() + static_cast<std::ptrdiff_t>(cells), cell_fill_.begin());
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        if (cloud.points[i].valid()) {
            const auto c = static_cast<std::size_t>(cell_of(cloud.points[i]));
            cell_points_[static_cast<std::size_t>(cell_fill_[c]++)] = static_cast<std::int32_t>(i);
        }
    }
}

void PickPlanner::gather_near(const cloud::OrganisedCloud& cloud, const GripperSolids& solids) {
    std::size_t count = 0;
    if (grid_x_ == 0) {
        near_points_.resize(0);
        return;
    }
    near_points_.resize(near_points_.capacity());
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    std::array<Eigen::Vector3d, kMaxGripperSolids> solid_lo;
    std::array<Eigen::Vector3d, kMaxGripperSolids> solid_hi;
    for (std::size_t s = 0; s < solids.count; ++s) {
        const GripperSolid& solid = solids.solids[s];
        const Eigen::Matrix3d r = solid.T_base_solid.linear();
        Eigen::Vector3d extent;
        if (solid.kind == SolidKind::box) {
            extent = r.cwiseAbs() * solid.half_extents;
        } else {
            for (int i = 0; i < 3; ++i) {
                const double along = std::abs(r(i, 2));
                extent[i] = along * solid.half_extents.z() +
                            solid.half_extents.x() * std::sqrt(std::max(0.0, 1.0 - along * along));
            }
        }
        solid_lo[s] = solid.T_base_solid.translation() - extent;
        solid_hi[s] = solid.T_base_solid.translation() + extent;
        lo = lo.cwiseMin(solid_lo[s]);
        hi = hi.cwiseMax(solid_hi[s]);
    }
    const int x0 = std::clamp(static_cast<int>((lo.x() - grid_origin_.x()) / cell_mm_), 0, grid_x_ - 1);
    const int x1 = std::clamp(static_cast<int>((hi.x() - grid_origin_.x()) / cell_mm_), 0, grid_x_ - 1);
    const int y0 = std::clamp(static_cast<int>((lo.y() - grid_origin_.y()) / cell_mm_), 0, grid_y_ - 1);
    const int y1 = std::clamp(static_cast<int>((hi.y() - grid_origin_.y()) / cell_mm_), 0, grid_y_ - 1);
    for (int cy = y0; cy <= y1; ++cy) {
        for (int cx = x0; cx <= x1; ++cx) {
            const auto c = static_cast<std::size_t>(cy * grid_x_ + cx);
            for (std::int32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
                const cloud::Point3f& p =
                    cloud.points[static_cast<std::size_t>(cell_points_[static_cast<std::size_t>(k)])];
                const Eigen::Vector3d q(p.x, p.y, p.z);
                for (std::size_t s = 0; s < solids.count; ++s) {
                    if ((q.array() >= solid_lo[s].array()).all() && (q.array() <= solid_hi[s].array()).all()) {
                        near_points_[count++] = p;
                        break;
                    }
                }
            }
        }
    }
    near_points_.resize(count);  // shrinking keeps the capacity
}

void PickPlanner::consider(const PartFinder& finder, int detection, int grasp_index,
                           const Eigen::Isometry3d& T_base_part, const GraspPlacement& placement, PickCandidate& best) {
    const Detection& d = finder.detections()[static_cast<std::size_t>(detection)];
    const PartModel& part = parts_.parts[static_cast<std::size_t>(d.part)];
    const GraspModel& grasp = part.grasps[static_cast<std::size_t>(grasp_index)];
    const GripperModel& gripper = grippers_.grippers[grasp.gripper_index];
    ++candidates_;
    PickCandidate c;
    c.detection = detection;
    c.grasp = grasp_index;
    c.part_centre = d.T_base_part.translation();
    c.T_base_tool = T_base_part * grasp_tool_pose(part.shape, grasp, placement);
    const auto reject = [&](RejectReason reason) {
        c.reason = reason;
        if (rejected_count_ < rejected_.size()) {
            rejected_[rejected_count_++] = c;
        }
    };
    const bool seen = placement.z == d.seen_z_mm && on_seen_stretch(d, part, grasp, gripper);
    if (!d.complete && !seen) {
        reject(RejectReason::incomplete);
        return;
    }
    if (!within_approach_angle(gripper, c.T_base_tool)) {
        reject(RejectReason::reach);
        return;
    }
    GripperSolidParams solid_params;
    solid_params.approach_mm = grasp.approach_mm;
    solid_params.clearance_mm = params_.clearance_mm;
    if (gripper.kind == GripperKind::parallel) {
        solid_params.opening_mm = approach_opening_mm(gripper, grasp_width_mm(part.shape, grasp, placement));
    }
    const GripperSolids solids = gripper_solids(gripper, c.T_base_tool, solid_params);
    if (gripper_hits_bin(solids, bin_planes_) != BinContact::none) {
        reject(RejectReason::collision_bin);
        return;
    }
    if (const auto hit = first_colliding_part(solids, others_, static_cast<std::size_t>(detection))) {
        c.colliding_part = static_cast<int>(*hit);
        reject(RejectReason::collision_part);
        return;
    }
    gather_near(finder.working_cloud(), solids);
    c.colliding_points =
        static_cast<int>(count_points_in_gripper(solids, near_points_, contact_ignore(gripper, solid_params)));
    if (c.colliding_points > params_.max_colliding_points) {
        reject(RejectReason::collision_cloud);
        return;
    }
    const double angle = approach_angle_deg(c.T_base_tool);
    c.score = d.score * (1.0 - 0.5 * angle / std::max(1.0, gripper.max_approach_angle_deg));
    if (best.detection < 0 || c.score > best.score) {
        best = c;
    }
}

void PickPlanner::consider_grasps(const PartFinder& finder, int detection, bool pitched_pass, PickCandidate& best) {
    const Detection& d = finder.detections()[static_cast<std::size_t>(detection)];
    const PartModel& part = parts_.parts[static_cast<std::size_t>(d.part)];
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    for (std::size_t g = 0; g < part.grasps.size(); ++g) {
        const GraspModel& grasp = part.grasps[g];
        const int gi = static_cast<int>(g);
        if (pitched_pass && (grasp.region != GraspRegion::side || grasp.kind != GraspKind::pinch)) {
            continue;
        }
        const Eigen::Matrix3d r = d.T_base_part.linear();
        if (grasp.region == GraspRegion::side) {
            // The surface line nearest straight up, a few heights on it.
            const Eigen::Vector3d u = r.transpose() * up;
            GraspPlacement placement;
            placement.angle_rad = std::atan2(u.y(), u.x());
            if (pitched_pass) {
                // The approach turned about the closing direction towards
                // -up, within the limit.
                const double max_pitch = params_.max_pinch_pitch_deg * M_PI / 180.0;
                placement.pitch_rad = std::clamp(std::atan2(u.z(), std::hypot(u.x(), u.y())), -max_pitch, max_pitch);
                if (std::abs(placement.pitch_rad) < M_PI / 180.0) {
                    continue;  // no straighter than square
                }
            }
            const auto consider_at = [&](double z) {
                placement.z = z;
                consider(finder, detection, gi, d.T_base_part, placement, best);
            };
            if (!d.complete && on_seen_stretch(d, part, grasp, grippers_.grippers[grasp.gripper_index])) {
                // Not fixed along the axis: only where the surface was seen.
                consider_at(d.seen_z_mm);
                continue;
            }
            const int n = std::max(1, params_.side_heights);
            for (int h = 0; h < n; ++h) {
                consider_at(n == 1 ? 0.5 * (grasp.z_min + grasp.z_max)
                                   : grasp.z_min + (grasp.z_max - grasp.z_min) * h / (n - 1));
            }
        } else if (grasp.region == GraspRegion::faces) {
            for (int f = 0; f < 6; ++f) {
                const auto face = static_cast<PartFace>(f);
                if (!grasp.allows(face) || (r * face_normal(face)).z() <= 0.2) {
                    continue;
                }
                GraspPlacement placement;
                placement.face = face;
                consider(finder, detection, gi, d.T_base_part, placement, best);
            }
        } else {
            // A point grasp, over the part's symmetry.
            const GraspPlacement placement;
            switch (part.symmetry) {
            case Symmetry::none:
                consider(finder, detection, gi, d.T_base_part, placement, best);
                break;
            case Symmetry::half_turns:
                consider(finder, detection, gi, d.T_base_part, placement, best);
                for (int a = 0; a < 3; ++a) {
                    consider(finder, detection, gi, turned(d.T_base_part, Eigen::Vector3d::Unit(a), M_PI), placement,
                             best);
                }
                break;
            case Symmetry::axial:
            case Symmetry::axial_flip:
                for (int step = 0; step < 12; ++step) {
                    const Eigen::Isometry3d t = turned(d.T_base_part, Eigen::Vector3d::UnitZ(), step * M_PI / 6);
                    consider(finder, detection, gi, t, placement, best);
                    if (part.symmetry == Symmetry::axial_flip) {
                        consider(finder, detection, gi, turned(t, Eigen::Vector3d::UnitX(), M_PI), placement, best);
                    }
                }
                break;
            case Symmetry::full: {
                // Turn the part so the grasp approaches straight down.
                Eigen::Isometry3d t = d.T_base_part;
                t.linear() = rotation_onto(grasp.approach.normalized(), -up);
                consider(finder, detection, gi, t, placement, best);
                break;
            }
            }
        }
    }
}

void PickPlanner::plan(const PartFinder& finder) {
    pick_count_ = 0;
    rejected_count_ = 0;
    candidates_ = 0;
    std::fill(used_.begin(), used_.end(), 0);
    const cloud::BinGeometry& bin = finder.bin().geometry;
    bin_planes_ = bin_planes(bin);
    bin_centre_ = bin.T_base_bin.translation();
    const std::span<const Detection> detections = finder.detections();
    others_.clear();
    for (const Detection& d : detections) {
        others_.push_back({parts_.parts[static_cast<std::size_t>(d.part)].shape, d.T_base_part});
    }
    index_cloud(finder.working_cloud());
    for (std::size_t k = 0; k < detections.size(); ++k) {
        PickCandidate best;
        const int detection = static_cast<int>(k);
        // Square to the surface first; a side pinch turned towards straight
        // down only for a part nothing else can take (a wall or neighbour
        // where the surface normal leans): its pads meet the shaft on a
        // slant, a less sure hold.
        consider_grasps(finder, detection, false, best);
        if (best.detection < 0) {
            consider_grasps(finder, detection, true, best);
        }
        if (best.detection >= 0 && pick_count_ < picks_.size()) {
            picks_[pick_count_++] = best;
        }
    }
    const auto key = [&](const PickCandidate& c) {
        switch (params_.order) {
        case PickOrder::highest:
            return -c.T_base_tool.translation().z();
        case PickOrder::bin_centre:
            return (c.T_base_tool.translation() - bin_centre_).head<2>().norm();
        case PickOrder::score:
            return -c.score;
        }
        return 0.0;
    };
    // Insertion sort: stable, a few dozen picks, and unlike std::stable_sort
    // it takes no temporary buffer from the heap.
    for (std::size_t k = 1; k < pick_count_; ++k) {
        const PickCandidate moving = picks_[k];
        const double moving_key = key(moving);
        std::size_t j = k;
        for (; j > 0 && key(picks_[j - 1]) > moving_key; --j) {
            picks_[j] = picks_[j - 1];
        }
        picks_[j] = moving;
    }
}

int PickPlanner::mark_picked(std::size_t pick) {
    if (pick >= pick_count_) {
        return 0;
    }
    used_[pick] = 1;
    int disturbed = 0;
    for (std::size_t k = 0; k < pick_count_; ++k) {
        if (!used_[k] && (picks_[k].part_centre - picks_[pick].part_centre).norm() <= params_.disturbed_radius_mm) {
            used_[k] = 1;
            ++disturbed;
        }
    }
    return disturbed;
}

}  // namespace binlight::pick
