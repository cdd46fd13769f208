# Single-arm demonstration datasets (the exs2d-demos format, README.md): writer, reader, checker.
exs2d_cc_library(AREA common NAME demos
  SRCS demo_records.cc demo_files.cc demo_writer.cc demo_dataset.cc dataset_check.cc
  HDRS demo_types.h demo_writer.h demo_dataset.h dataset_check.h demo_records.h demo_files.h
  PUBLIC_DEPS exs2d::common::camera_intrinsics exs2d::common::observation exs2d::common::domain Eigen3::Eigen opencv_core absl::status
    absl::statusor absl::strings
  PRIVATE_DEPS exs2d::common::status nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc
    absl::str_format absl::time)

exs2d_cc_test(AREA common NAME demos
  SRCS test/demo_writer_test.cc test/demo_dataset_test.cc test/dataset_check_test.cc test/demo_test_data.cc
  DEPS exs2d::common::demos nlohmann_json::nlohmann_json opencv_imgcodecs absl::strings absl::str_format
    Threads::Threads)
