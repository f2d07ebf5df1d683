// One-to-one assignment with a gate: rows (e.g. this frame's hands) to columns (e.g. tracks
// or ground-truth hands) so that the total cost is least, a row left unassigned costing
// `gate` (so only pairs cheaper than the gate are ever used). Exact (branch and bound over
// all assignments) for up to 6 rows and 6 columns, greedy by cost beyond. Used by the hand
// identities (hands/identity.h) and the per-hand evaluation (eval/hands.h).
#pragma once

#include <vector>

namespace gausshand {

// cost[r][c] (every row the same length); returns the column of each row, -1 for none.
std::vector<int> GatedAssignment(const std::vector<std::vector<double>>& cost, double gate);

}  // namespace gausshand
