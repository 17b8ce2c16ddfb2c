# Every dependency comes from a Debian package (scripts/install-deps.sh installs them).
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(SLEEF REQUIRED IMPORTED_TARGET sleef)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # viz: scene drawing
find_package(pugixml REQUIRED)  # ngsim: CommonRoad XML (libpugixml-dev)
if(SRATRL_WITH_TORCH)
  find_package(Torch REQUIRED)  # Debian's libtorch-dev (with libopenblas0-openmp, see scripts/install-deps.sh)
  pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)  # rl: the CRC-32 checks LibTorch's zip reader skips
  find_package(ZLIB REQUIRED)  # rl: crc32 of a teacher's files (zlib1g-dev, minizip's own dependency)
  # rl's native engine: oneDNN (libdnnl-dev, the 2.6 LibTorch links). Its CMake package also demands OpenCL
  # headers for the GPU runtime, which the CPU engine never uses: the library and header are found directly.
  find_library(DNNL_LIBRARY NAMES dnnl REQUIRED)
  find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
  add_library(DNNL::dnnl UNKNOWN IMPORTED)
  set_target_properties(DNNL::dnnl PROPERTIES IMPORTED_LOCATION "${DNNL_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${DNNL_INCLUDE_DIR}")
endif()
if(SRATRL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(SRATRL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(SRATRL_BUILD_PYTHON)
  # Debian's interpreter (its numpy and pytest), not whichever python3 is first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 REQUIRED CONFIG)  # pybind11-dev
endif()
