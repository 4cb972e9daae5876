// The subcommands of the `tensepose` tool. Each takes its arguments after the subcommand name
// and returns the process exit code; errors are printed to stderr.
#pragma once

#include <string>
#include <vector>

namespace tp::cli {

using Args = std::vector<std::string>;

// tensepose deform MESH --skeleton S.json|S.tgf|S.glb --pose P.json -o OUT [--gamma G]
//                       [--stiffness C] [--blend linear|dq] [--stats]
int deform(const Args& args);
// tensepose weights MESH --skeleton S.json|S.tgf -o W.csv [--gamma G]
int weights(const Args& args);
// tensepose rig MESH --skeleton S.json|S.tgf|S.glb --pose P.json -o OUT.glb [--gamma G]
//                    [--stiffness C] [--stats]
// P.json: one pose, or an array of poses (one animation keyframe each, rig.h).
int rig(const Args& args);
// tensepose info MESH
int info(const Args& args);

}  // namespace tp::cli
