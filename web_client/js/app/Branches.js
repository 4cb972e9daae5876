// Branches: the skeleton's branches, derived from its segments (design/STGM.md section 1): a
// branch is a maximal chain of segments between joints whose degree is not 2 (ends, junctions);
// a closed loop of degree-2 joints is one branch too. A user selects a branch to move it as one.

// jointIds: string[]; segments: [idA, idB][] -> [{joints: string[] in chain order,
// segments: number[] indices into `segments`, closed: boolean}].
export function computeBranches(jointIds, segments) {
  const incident = new Map(jointIds.map((id) => [id, []]));
  segments.forEach(([a, b], index) => {
    incident.get(a)?.push(index);
    incident.get(b)?.push(index);
  });
  const used = new Uint8Array(segments.length);
  const degree = (id) => incident.get(id).length;
  const other = (index, id) => (segments[index][0] === id ? segments[index][1] : segments[index][0]);

  function walk(start, firstSegment) {
    const joints = [start];
    const chain = [];
    let id = start;
    let index = firstSegment;
    while (index !== undefined && !used[index]) {
      used[index] = 1;
      chain.push(index);
      id = other(index, id);
      joints.push(id);
      if (degree(id) !== 2) break;
      index = incident.get(id).find((next) => !used[next]);
    }
    return { joints, segments: chain, closed: id === start };
  }

  const branches = [];
  for (const id of jointIds) {
    if (degree(id) === 2) continue;
    for (const index of incident.get(id)) if (!used[index]) branches.push(walk(id, index));
  }
  // What is left are loops made only of degree-2 joints.
  for (const id of jointIds) {
    for (const index of incident.get(id)) {
      if (!used[index]) {
        const loop = walk(id, index);
        loop.joints.pop(); // the walk came back to its start
        branches.push(loop);
      }
    }
  }
  return branches;
}
