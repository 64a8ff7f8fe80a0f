// A view's points thinned to a few spread over the image, for the closed
// form's many cheap evaluations (estimation/closed_form/chain_closed_form.cc
// scores its candidates and profiles f on them): a view's pose has 6
// degrees of freedom, so a couple of dozen points spread over the image fix
// it nearly as well as the 400 corners of a large board.
#ifndef ACTIVECAL_ESTIMATION_CLOSED_FORM_POINT_THINNING_H_
#define ACTIVECAL_ESTIMATION_CLOSED_FORM_POINT_THINNING_H_

#include <cstddef>
#include <optional>
#include <vector>

#include "estimation/dataset/dataset.h"

namespace activecal {

// At most `n` of `points` (all of them when there are no more), in their
// order: their bounding box in the image cut into a grid of at most n
// near-square cells, the point nearest each cell's centre; cells left empty
// (a tilted board) give their places to others, taken with a stride coprime
// with any row length. Spread, not a stride over the list: a stride that
// divides the row length keeps one column, collinear points that fix no pose.
std::vector<PointObservation> SpreadPoints(const std::vector<PointObservation>& points, size_t n);

// The dataset with every view's points thinned by SpreadPoints to at most n
// (segments and conics kept); nullopt when no view has more than n, so that
// callers keep reading the dataset itself.
std::optional<Dataset> ThinnedPoints(const Dataset& dataset, size_t n);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_CLOSED_FORM_POINT_THINNING_H_
