#pragma once
// Catheters the model tests share.
#include "cathnav/model/kinematics.hpp"

namespace cathnav::model::test_support {

inline const CatheterParams kThesisCatheter{50.0, 5.0, 1.17};   // §4.1
inline const CatheterParams kFigure28Catheter{60.0, 10.0, 1.17};  // figure 2.8

}  // namespace cathnav::model::test_support
