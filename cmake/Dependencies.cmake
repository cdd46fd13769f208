# Every third-party dependency of the project, found once. Versions are the Debian 12 packages that the entry
# script (./exs2d) installs; README.md lists them.
find_package(Threads REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(gRPC 1.51 CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs dnn videoio calib3d aruco)
# Optional: the RealSense SDK (not a Debian package; services/arm_gateway/camera/README.md says how to install it).
# Found, the arm gateway gets the `librealsense` camera driver.
find_package(realsense2 CONFIG QUIET)
find_package(fcl 0.7 CONFIG REQUIRED)
find_package(urdfdom CONFIG REQUIRED)
find_package(ompl CONFIG REQUIRED)
find_package(mujoco CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CURL REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 token fingerprints in the audit log
find_package(PkgConfig REQUIRED)
# libtorch (Debian libtorch-dev 1.13, CPU): the learned grounding agent trains and serves in process.
find_package(Torch 1.13 CONFIG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# HTTP/1.1 server for /metrics and the orchestrator's console (Debian libcpp-httplib-dev 0.11).
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# zstd: task recordings are chunked, zstd-compressed MCAP (Debian libzstd-dev).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

if(EXS2D_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(EXS2D_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()

set(EXS2D_PROTOC $<TARGET_FILE:protobuf::protoc>)
set(EXS2D_GRPC_CPP_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
# The grpc-proto package ships the standard health and reflection contracts.
set(EXS2D_GRPC_PROTO_DIR /usr/share/grpc-proto)

# OMPL 1.5.2's CMake config exports variables, not a target (its libraries already list Boost and ODE): wrap
# them in one.
add_library(exs2d_third_party_ompl INTERFACE)
target_include_directories(exs2d_third_party_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(exs2d_third_party_ompl INTERFACE ${OMPL_LIBRARIES})
add_library(exs2d::third_party::ompl ALIAS exs2d_third_party_ompl)

# Torch's CMake config exports TORCH_LIBRARIES / TORCH_INCLUDE_DIRS; one target for them.
add_library(exs2d_third_party_torch INTERFACE)
target_include_directories(exs2d_third_party_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
target_link_libraries(exs2d_third_party_torch INTERFACE ${TORCH_LIBRARIES})
add_library(exs2d::third_party::torch ALIAS exs2d_third_party_torch)
