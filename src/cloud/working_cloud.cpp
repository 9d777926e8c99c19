#include "cloud/working_cloud.hpp"

#include <stdexcept>
#include <string>

namespace binlight::cloud {

void sample_into_frame(const OrganisedCloud& in, const Eigen::Isometry3d& T_out_in, int stride, OrganisedCloud& out) {
    if (stride < 1) {
        throw std::invalid_argument("sample_into_frame: stride " + std::to_string(stride) + " is below 1");
    }
    if (out.width != sampled_extent(in.width, stride) || out.height != sampled_extent(in.height, stride) ||
        out.points.size() != static_cast<std::size_t>(out.width) * out.height) {
        throw std::invalid_argument("sample_into_frame: the output is " + std::to_string(out.width) + "x" +
                                    std::to_string(out.height) + ", not the sampled size of " +
                                    std::to_string(in.width) + "x" + std::to_string(in.height));
    }
    const Eigen::Matrix3f rotation = T_out_in.linear().cast<float>();
    const Eigen::Vector3f translation = T_out_in.translation().cast<float>();
    for (int row = 0; row < out.height; ++row) {
        const int source_row = sampled_pixel(row, stride, in.height);
        for (int col = 0; col < out.width; ++col) {
            const Point3f& p = in.at(sampled_pixel(col, stride, in.width), source_row);
            Point3f& q = out.at(col, row);
            if (!p.valid()) {
                q = Point3f{};
                continue;
            }
            const Eigen::Vector3f moved = rotation * Eigen::Vector3f(p.x, p.y, p.z) + translation;
            q = {moved.x(), moved.y(), moved.z()};
        }
    }
}

}  // namespace binlight::cloud
