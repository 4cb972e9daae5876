// `tensepose deform`: one pose solved and blended, the mesh written (commands.h).
#include <cstdio>
#include <fstream>

#include "command_line.h"
#include "rigged_mesh.h"
#include "tensepose/bridge/pose_convert.h"
#include "tensepose/core/mesh_io.h"
#include "tensepose/protocol/pose_doc.h"

namespace tp::cli {
namespace {

// The solved joint transforms, for other tools to apply the same pose: each maps a rest point x
// to position + rotation * (x - rest_position) (rotation [x,y,z,w], as in pose documents).
nlohmann::json joints_json(const Deformer& d) {
  nlohmann::json joints = nlohmann::json::array();
  for (std::size_t j = 0; j < d.skeleton().joints.size(); ++j) {
    const JointState st = d.joint_state(static_cast<std::int32_t>(j));
    const Eigen::Vector3d& rest = d.skeleton().joints[j].rest_position;
    joints.push_back(
        {{"name", d.skeleton().joints[j].name},
         {"rest_position", {rest.x(), rest.y(), rest.z()}},
         {"position", {st.position.x(), st.position.y(), st.position.z()}},
         {"rotation", {st.rotation.x(), st.rotation.y(), st.rotation.z(), st.rotation.w()}},
         {"fixed", st.fixed}});
  }
  return {{"joints", joints}};
}

}  // namespace

int deform(const Args& args) {
  const CommandLine p = parse(args, {"--skeleton", "--pose", "--output", "--gamma", "--stiffness",
                                     "--blend", "--smoothing", "--joints-out"});
  if (!p.error.empty()) return fail(p.error);
  if (!p.options.count("--pose")) return fail("missing --pose");
  if (!p.options.count("--output")) return fail("missing -o OUT");
  const std::string out_path = p.options.at("--output");
  if (Result<MeshFormat> f = mesh_format_from_path(out_path); !f)
    return fail(out_path + ": " + f.error().message());

  std::string error;
  std::optional<RiggedMesh> s = open_rigged_mesh(p, error);
  if (!s) return fail(error);
  Deformer& d = *s->deformer;

  const std::string pose_path = p.options.at("--pose");
  const std::optional<nlohmann::json> json = read_json_file(pose_path, error);
  if (!json) return fail(error);
  protocol::Result<protocol::PoseDoc> doc = protocol::pose_from_json(*json);
  if (!doc) return fail(describe(doc.error(), pose_path));
  protocol::Result<PoseEdit> edit = bridge::to_core(doc.value(), d.skeleton());
  if (!edit) return fail(describe(edit.error(), pose_path));
  if (Status st = d.apply(edit.value()); !st) return fail(pose_path + ": " + st.message());

  const StgmSolveReport report = d.solve();
  const auto t0 = Clock::now();
  Positions deformed;
  d.deform(deformed);
  const double blend_ms = ms_since(t0);
  std::ofstream joints_out;
  if (auto j = p.options.find("--joints-out"); j != p.options.end()) {
    joints_out.open(j->second);
    if (!joints_out) return fail("cannot write " + j->second);
  }
  if (Status st = save_mesh_file(out_path, d.mesh(), deformed); !st)
    return fail(st.message());  // names the file
  if (joints_out.is_open()) {
    joints_out << joints_json(d).dump(2) << '\n';
    if (!joints_out) return fail("error writing " + p.options.at("--joints-out"));
  }
  if (!report.converged)
    std::fprintf(stderr, "tensepose: warning: the STGM solver did not converge\n");
  if (p.stats) {
    const nlohmann::json stats = {{"vertices", d.mesh().num_vertices()},
                                  {"faces", d.mesh().num_faces()},
                                  {"weights_ms", s->weights_ms},
                                  {"build_ms", s->build_ms},
                                  {"solve_ms", report.solve_ms},
                                  {"blend_ms", blend_ms},
                                  {"solver_iterations", report.iterations},
                                  {"solver_substeps", report.substeps},
                                  {"residual", report.residual},
                                  {"converged", report.converged},
                                  {"regionless_joints", regionless_names(d)}};
    std::printf("%s\n", stats.dump().c_str());
  }
  return 0;
}

}  // namespace tp::cli
