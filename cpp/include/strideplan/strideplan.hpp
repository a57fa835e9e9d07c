/// @file strideplan.hpp
/// Umbrella header: every public header of the real-time core (target strideplan::strideplan),
/// one include per line. The offline kernels (strideplan::offline) have their own headers.
#pragma once

#include "strideplan/capability.hpp"
#include "strideplan/constraints.hpp"
#include "strideplan/envelope.hpp"
#include "strideplan/planner.hpp"
#include "strideplan/status.hpp"
#include "strideplan/supply.hpp"
#include "strideplan/table.hpp"
#include "strideplan/table_io.hpp"
#include "strideplan/thermal.hpp"
#include "strideplan/types.hpp"
#include "strideplan/version.hpp"
