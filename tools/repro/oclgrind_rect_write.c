// oclgrind 21.10 --uninitialized: a buffer filled by host writes that are not
// one whole write at offset 0 (here: clEnqueueWriteBufferRect, two rows) is
// reported as uninitialized although every byte the kernel reads was written.
// Build: cc tools/repro/oclgrind_rect_write.c -o /tmp/repro -lOpenCL
// Run:   oclgrind --uninitialized /tmp/repro whole   (no report)
//        oclgrind --uninitialized /tmp/repro rect    (6 reports, same bytes)
// docs/reliability.md explains why (oclgrind's ShadowMemory::allocate).
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <stdio.h>
#include <string.h>

static const char* src =
    "__kernel void copy(__global const int* in, __global int* out) {\n"
    "  const int i = get_global_id(0);\n"
    "  out[i] = in[i] > 0 ? in[i] : 0;\n"
    "}\n";

int main(int argc, char** argv) {
  const int rect = argc > 1 && strcmp(argv[1], "rect") == 0;
  cl_platform_id p;
  cl_device_id d;
  clGetPlatformIDs(1, &p, NULL);
  clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 1, &d, NULL);
  cl_context c = clCreateContext(NULL, 1, &d, NULL, NULL, NULL);
  cl_command_queue q = clCreateCommandQueue(c, d, 0, NULL);
  cl_program prog = clCreateProgramWithSource(c, 1, &src, NULL, NULL);
  clBuildProgram(prog, 1, &d, "", NULL, NULL);
  cl_kernel k = clCreateKernel(prog, "copy", NULL);
  int host[8] = {1, 2, 3, 4, 5, 6, 7, 8}, out[8];
  cl_mem in = clCreateBuffer(c, CL_MEM_READ_ONLY, sizeof host, NULL, NULL);
  cl_mem res = clCreateBuffer(c, CL_MEM_WRITE_ONLY, sizeof out, NULL, NULL);
  if (rect) {  // 2 rows of 4 ints, dense on both sides: the same 32 bytes
    const size_t origin[3] = {0, 0, 0}, region[3] = {4 * sizeof(int), 2, 1};
    clEnqueueWriteBufferRect(q, in, CL_TRUE, origin, origin, region, 4 * sizeof(int), 0,
                             4 * sizeof(int), 0, host, 0, NULL, NULL);
  } else {
    clEnqueueWriteBuffer(q, in, CL_TRUE, 0, sizeof host, host, 0, NULL, NULL);
  }
  clSetKernelArg(k, 0, sizeof in, &in);
  clSetKernelArg(k, 1, sizeof res, &res);
  const size_t global = 8;
  clEnqueueNDRangeKernel(q, k, 1, NULL, &global, NULL, 0, NULL, NULL);
  clEnqueueReadBuffer(q, res, CL_TRUE, 0, sizeof out, out, 0, NULL, NULL);
  for (int i = 0; i < 8; ++i) printf("%d ", out[i]);
  printf("(%s)\n", rect ? "rect" : "whole");
  return 0;
}
