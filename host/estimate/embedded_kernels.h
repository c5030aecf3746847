// Access to the OpenCL sources that cmake/embed_kernels.cmake compiles into the binary.
#pragma once
#include <string_view>

namespace tpde {
// The full source of kernels/NAME (with the shared headers inlined); throws if unknown.
std::string_view embedded_kernel(std::string_view name);
}  // namespace tpde
