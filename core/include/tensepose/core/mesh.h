// Mesh: the triangle mesh being posed, as plain indexed arrays.
//
// Rows of `positions` are vertices (#V by 3, world units), rows of `faces` are triangles
// (#F by 3, counter-clockwise seen from outside, indices into positions). The vertex order is the
// order of the input file and is never changed afterwards: every output (deformed mesh, frames,
// weights) is indexed the same way, so results can be compared vertex by vertex with the input.
// Rest positions never change after load; deformed positions live elsewhere.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace tp {

using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Faces = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  Positions positions;  // #V by 3
  Faces faces;          // #F by 3

  Eigen::Index num_vertices() const { return positions.rows(); }
  Eigen::Index num_faces() const { return faces.rows(); }
};

struct BoundingBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  double diagonal() const { return (max - min).norm(); }
};

// Bounding box of the vertices referenced by at least one face (unreferenced vertices ignored;
// all vertices when the mesh has no faces).
BoundingBox bounding_box(const Mesh& mesh);

}  // namespace tp
