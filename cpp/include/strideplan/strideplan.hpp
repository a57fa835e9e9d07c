/// @file strideplan.hpp
/// Umbrella header: every public header of strideplan, one include per line.
#pragma once

#include "strideplan/capability.hpp"
#include "strideplan/chain_dynamics.hpp"
#include "strideplan/envelope.hpp"
#include "strideplan/forcemap.hpp"
#include "strideplan/planner.hpp"
#include "strideplan/stance.hpp"
#include "strideplan/status.hpp"
#include "strideplan/table.hpp"
#include "strideplan/table_io.hpp"
#include "strideplan/thermal.hpp"
#include "strideplan/types.hpp"
#include "strideplan/version.hpp"
