#pragma once
// Every option the OpenCL programs are built with, in one place, each with what
// it costs. Changing one can break bit-exactness with the CPU reference; the
// conformance suite is the judge.
namespace adhuc::opencl {

// -cl-std=CL1.2
//   The language every kernel is written in, so any OpenCL 1.2+ device
//   (PoCL, NVIDIA, AMD, Intel, ARM Mali) compiles the same thing. Cost: none.
// -cl-fp32-correctly-rounded-divide-sqrt
//   Float / and sqrt rounded exactly as IEEE 754 and as the host does; without
//   it OpenCL allows 2.5 ulp (divide) and 3 ulp (sqrt). Cost: a few more
//   instructions per divide/sqrt on GPUs; the device must report
//   CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT (checked when a context is made).
// Deliberately absent:
//   -cl-fast-relaxed-math, -cl-mad-enable, -cl-unsafe-math-optimizations,
//   -cl-finite-math-only: each lets the compiler change float results.
//   -cl-denorms-are-zero: the host keeps denormals.
// Fused multiply-add is turned off in the source (#pragma OPENCL FP_CONTRACT
// OFF, first line of every .cl, enforced by the build), since OpenCL C's
// default is ON and PoCL compiles with contraction on.
inline constexpr const char* kProgramBuildOptions =
    "-cl-std=CL1.2 -cl-fp32-correctly-rounded-divide-sqrt";

// Vendor switch: ADHUC_OPENCL_ASSUME_CORRECT_ROUNDING=1 accepts a device that
// does not report CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT. Meant for oclgrind's
// simulator (the memory and race checker of tools/oclgrind.sh), which runs the
// kernels' IR with the host's IEEE divide and sqrt but reports no fp32
// config bit. Cost: on a device whose divide or sqrt is really inexact,
// results drift by up to 3 ulp; the conformance suite compares every byte, so
// that shows as failed cases, never as silently different numbers there. The
// switch is printed in the backend's description whenever it is used.
inline constexpr const char* kAssumeCorrectRoundingVariable =
    "ADHUC_OPENCL_ASSUME_CORRECT_ROUNDING";

}  // namespace adhuc::opencl
