/// @file planner_kernels_base.cpp
/// The planner kernels for the build's baseline ISA (SSE2 on x86-64, NEON on ARM, ...).
#define STRIDEPLAN_KERNEL_NS kernel_base
#include "planner_kernels.inl"
