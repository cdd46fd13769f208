// The tensor contract of each model the model backend runs. A model (an ONNX file, or a model on the KServe
// server) is usable iff it has these input and output names, shapes and dtypes; outputs beyond these are
// ignored. Every tensor is FP32, NCHW / row-major. S, N, D, R are configuration (model_config.h).
//
// detector (OWL-ViT image tower + box head; the class head runs in C++ with text embeddings from the query
// embedding table, exactly as OWL-ViT's class_predictor does):
//   in  pixel_values        [1, 3, S, S]  the heightmap colormap (RGB), zero-padded at the bottom/right to a
//                                         square, resized to S x S (bilinear), (x / 255 - CLIP mean) / CLIP std
//   out image_class_embeds  [1, N, D]     per-patch class embeddings (normalised in C++)
//       logit_shift         [1, N, 1]
//       logit_scale         [1, N, 1]     logit[n, q] = (ê_n · t̂_q + shift_n) * scale_n; score = sigmoid(logit)
//       pred_boxes          [1, N, 4]     (cx, cy, w, h) in [0, 1] of the padded square
// segmenter (SAM image encoder + prompt encoder + mask decoder exported as one graph, single-mask output):
//   in  image               [1, 3, S, S]  the colormap padded and resized as above, (x - SAM mean) / SAM std
//                                         on 0..255
//       box                 [1, 4]        (x0, y0, x1, y1) in input pixels
//   out masks               [1, 1, S, S]  logits, > 0 inside
//       iou_predictions     [1, 1]        predicted mask quality
// pick (CLIPort / Transporter attention stream):
//   in  rgbd                [1, 6, 320, 160]  ModelInputAdapter window (rows along +y, columns along +x):
//                                         channels R, G, B as (x / 255 - 0.18877631) / 0.07276466 and three
//                                         copies of the height as (h - 0.00509261) / 0.00903967 (Ravens)
//   out pick_logits         [1, 1, 320, 160]
// place (CLIPort / Transporter transport stream):
//   in  rgbd                [1, 6, 320, 160]  as above
//       pick_px             [1, 2]        the chosen pick pixel (row, col) in the model window
//   out place_logits        [1, R, 320, 160]  bin k: the held object turns by -2πk/R about world z (Ravens:
//                                         p1_theta = 2πk/R, place rotation = -p1_theta)
//
// Post-processing in C++: masked argmax over pixels (pick) and over pixels x rotations (place), model pixel →
// world with ModelInputAdapter::ModelPixelToWorld (Ravens pix_to_xyz).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONTRACTS_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONTRACTS_H_

#include <array>

namespace exs2d::grounding::contract {

inline constexpr char kDetector[] = "detector";
inline constexpr char kSegmenter[] = "segmenter";
inline constexpr char kPick[] = "pick";
inline constexpr char kPlace[] = "place";

inline constexpr char kPixelValues[] = "pixel_values";
inline constexpr char kImageClassEmbeds[] = "image_class_embeds";
inline constexpr char kLogitShift[] = "logit_shift";
inline constexpr char kLogitScale[] = "logit_scale";
inline constexpr char kPredBoxes[] = "pred_boxes";
inline constexpr char kImage[] = "image";
inline constexpr char kBox[] = "box";
inline constexpr char kMasks[] = "masks";
inline constexpr char kIouPredictions[] = "iou_predictions";
inline constexpr char kRgbd[] = "rgbd";
inline constexpr char kPickPx[] = "pick_px";
inline constexpr char kPickLogits[] = "pick_logits";
inline constexpr char kPlaceLogits[] = "place_logits";

inline constexpr std::array<float, 3> kClipMean = {0.48145466f, 0.4578275f, 0.40821073f};
inline constexpr std::array<float, 3> kClipStd = {0.26862954f, 0.26130258f, 0.27577711f};
inline constexpr std::array<float, 3> kSamMean = {123.675f, 116.28f, 103.53f};
inline constexpr std::array<float, 3> kSamStd = {58.395f, 57.12f, 57.375f};
inline constexpr float kRavensColorMean = 0.18877631f;
inline constexpr float kRavensColorStd = 0.07276466f;
inline constexpr float kRavensDepthMean = 0.00509261f;
inline constexpr float kRavensDepthStd = 0.00903967f;

}  // namespace exs2d::grounding::contract

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_CONTRACTS_H_
