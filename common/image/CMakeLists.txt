# Image codec (PNG, JPEG, raw RGB, raw depth) on OpenCV, for the plain EncodedImage struct.
exs2d_cc_library(AREA common NAME image
  SRCS image_codec.cc
  HDRS encoded_image.h image_codec.h
  PUBLIC_DEPS ${OpenCV_LIBS} absl::status absl::statusor absl::strings
  PRIVATE_DEPS exs2d::common::status)

exs2d_cc_test(AREA common NAME image SRCS test/image_codec_test.cc DEPS exs2d::common::image)

exs2d_cc_benchmark(AREA common NAME image_codec SRCS benchmark/image_codec_benchmark.cc DEPS exs2d::common::image)
