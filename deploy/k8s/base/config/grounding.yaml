# exs2d_grounding configuration. Every key can be overridden by an environment variable:
# EXS2D_GROUNDING_<KEY> with dots as underscores (backend -> EXS2D_GROUNDING_BACKEND,
# model.kserve.target -> EXS2D_GROUNDING_MODEL_KSERVE_TARGET). The workspace comes with every request.
server:
  host: 127.0.0.1               # containers set 0.0.0.0 (EXS2D_GROUNDING_SERVER_HOST)
  port: 50052
  log_level: info
  shutdown_grace_s: 10
backend: classical              # classical (embedded, OpenCV) | model (OWL-ViT + SAM + CLIPort) | learned (trained here) | oracle (sim ground truth)
limits:
  max_image_pixels: 16777216    # per decoded observation image
  max_queries: 64               # Detect
  max_heightmap_pixels: 1048576 # ComputeHeightmap grid
  observation_store_capacity: 4 # decoded observations kept for GroundSubtask.observation_id (0 = off)
classical:
  pixel_size_m: 0.003125        # Ravens
  max_grid_pixels: 1048576      # larger workspaces are INVALID_ARGUMENT
  scene_cache_capacity: 8       # parsed observations kept (DescribeScene + GroundSubtask parse once)
  floor_tolerance_m: 0.005
  table_rgb: [64, 64, 64]       # the sim's table (rgba 0.25 under the headlight)
  hole_rgb: [51, 51, 51]        # kit hole markings (Ravens 0.2)
  lightness_weight: 0.5
  max_color_distance: 35.0
  palette:                      # Ravens' Tableau colours (docs/architecture.md §5)
    - {name: blue, rgb: [78, 121, 167]}
    - {name: red, rgb: [255, 87, 89]}
    - {name: green, rgb: [89, 169, 79]}
    - {name: orange, rgb: [242, 142, 43]}
    - {name: yellow, rgb: [237, 201, 72]}
    - {name: purple, rgb: [176, 122, 161]}
    - {name: pink, rgb: [255, 157, 167]}
    - {name: cyan, rgb: [118, 183, 178]}
    - {name: brown, rgb: [156, 117, 95]}
    - {name: gray, rgb: [186, 176, 172]}
    - {name: white, rgb: [255, 255, 255]}
  block_size_m: 0.04
  bowl_min_size_m: 0.09
  bowl_wall_height_m: 0.035
  zone_max_height_m: 0.006
  zone_min_size_m: 0.08
  kit_min_area_m2: 0.025
  kit_max_height_m: 0.012
  min_object_area_m2: 0.00012
  kit_hole_inflate_m: 0.002
  min_shape_score: 0.45
  fixed_mask_size_m: 0.08
  refine_crop_size_m: 0.12
  gripper:                      # grasps for a parallel gripper: each request's end_effector (the cell's, from the
                                # arm gateway via the orchestrator) chooses them, with its own stroke, width, depth
    enabled: false              # true: gripper grasps for a request that names no end effector (a client that
                                # predates it); a suction request is then FAILED_PRECONDITION
    stroke_m: 0.07              # these four only with enabled and no end_effector in the request
    finger_width_m: 0.02
    finger_thickness_m: 0.008
    grasp_depth_m: 0.015
    clearance_m: 0.005          # the coordinator's collision_padding_m
model:                          # used when backend: model (README.md: tensor contracts, export, serving)
  runtime: onnx                 # onnx (in-process OpenCV DNN) | kserve (KServe v2 / Triton over gRPC)
  detector:
    onnx_path: /models/owlvit_image.onnx
    served_name: owlvit
    input_size: 768
    query_embeddings: /models/owlvit_queries.json
    threshold: 0.1
    nms_iou: 0.3
  segmenter:
    onnx_path: /models/sam_box.onnx
    served_name: sam
    input_size: 1024
  pick:
    onnx_path: /models/cliport_pick.onnx
    served_name: cliport_pick
  place:
    onnx_path: /models/cliport_place.onnx
    served_name: cliport_place
    rotations: 36
  onnx:
    instances: 2                # cv::dnn::Net copies per model (concurrent forwards)
  kserve:
    target: 127.0.0.1:8001      # Triton's default gRPC port
    model_version: ""
    timeout_s: 10
    ready_timeout_s: 60
  describe_queries: [red block, blue block, green block, yellow block, orange block, purple block,
                     red bowl, blue bowl, green bowl, yellow bowl, green zone, blue zone, brown zone]
  pixel_size_m: 0.003125
  fixed_mask_size_m: 0.08
  refine_crop_size_m: 0.12
learned:                        # used when backend: learned (backends/learned/README.md); detection = classical
  model_path: services/grounding/backends/learned/weights/exs2d_learned.pt   # relative to the working directory
  threads: 1                    # libtorch threads per forward pass (the service runs several workers)
  fixed_mask_size_m: 0.08
  refine_crop_size_m: 0.12
oracle:                         # used when backend: oracle (backends/oracle/README.md): simulated cells only
  arm_gateway_target: ""        # the arm gateway holding the worlds; tools/stack.sh --grounder oracle sets it
  tls: {enabled: false, ca_file: "", cert_file: "", key_file: "", server_name: ""}   # as the gateway's server.tls
  token_file: ""                # bearer token when the gateway has server.auth
  timeout_s: 5
  pixel_size_m: 0.003125
