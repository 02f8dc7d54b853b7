# ipa2012_no_warp: the 2012 "old system" of Bormann et al. (ICRA 2013, section on
# perspective normalisation): saliency runs on the camera image directly, without the
# bird's-eye warp. The paper shows it is clearly worse; kept as a graph for comparison.
# Every other node and constant is ipa2013's (docs/algorithm.md); only the warp node
# is replaced by camera_view, which hands the camera image downstream with a projective
# pixel <-> floor mapping so that detections and the dirt map still land in the world.
#
#   dirtflow run graphs/ipa2012_no_warp.yaml                      # on the built-in synthetic scene
#   dirtflow run graphs/ipa2012_no_warp.yaml --input <folder|bag>  # on recorded data
#
#   source -> segmentation -> view -+-> saliency -> normalise -+-> threshold -> map
#                                   +-> lines -----------------+
name: ipa2012_no_warp
description: The 2012 system without perspective normalisation (saliency on the camera image; otherwise ipa2013)
threads: 0          # all cores
max_in_flight: 4    # frames in the pipeline at once

source:
  # The built-in synthetic scene; --input replaces it with a reader for the path.
  plugin: synthetic_scene
  params: {floor: office, dirt: paper2, seed: 1}

nodes:
  # Floor plane by RANSAC on the full cloud: 5 cm inliers, 100 iterations, refit,
  # at least 100 points, normal within 60 deg of vertical, |z_W| < 0.3 m, 3 tries.
  # No hole closing: the reference blackens every non-inlier pixel.
  - name: segmentation
    plugin: ground_segmentation
    params:
      inlier_distance: 0.05
      ransac_iterations: 100
      refine_coefficients: true
      refine_distance: 0.0
      min_plane_points: 100
      max_normal_angle_deg: 60.0
      max_floor_height: 0.3
      floor_search_iterations: 3
      fit_subsample: full
      refit_sample_points: 0
      close_holes_px: 0

  # No warp: the camera image itself, non-floor pixels black (the reference's plane
  # colour image), valid = the floor mask eroded by 1 px. The mapping is the warp's
  # plane frame (300 px/m, centred over the floor within 3 m) plus the exact homography
  # camera pixel -> that frame, so pixel -> world stays exact while dirt size varies
  # with distance (the reason the paper's warp wins).
  - name: view
    plugin: camera_view
    params:
      pixels_per_metre: 300.0
      max_distance: 3.0
      min_floor_pixels: 100
      valid_erode_px: 1
      black_outside_floor: true

  # On the camera image (640x480, as the warp's output): spectral residual with the
  # reference arithmetic: ratio 0.25, |Re| of the
  # unscaled inverse DFT, no squaring, channel mean, three 3x3 Gaussian passes with
  # OpenCV's fixed [1/4 1/2 1/4] kernel (sigma 0), no log guard; floor mask
  # dilated 2x and eroded 35x (3x3, counts not scaled with width, no vertical
  # pass); the W/20 border band keeps its saliency (the reference's zero padding
  # of a sub-matrix re-reads the band from the image).
  - name: saliency
    plugin: spectral_residual_saliency
    params:
      variant: reference
      image_size_ratio: 0.25
      blur_iterations: 3
      blur_sigma: 0.0
      log_epsilon: 0.0
      mask_dilate_iterations: 2
      mask_erode_iterations: 35
      mask_vertical_erode_iterations: 0
      scale_mask_with_width: false
      zero_border: false

  # D_s = (D - min D_a) min(1, max D_a / M) / (max D_a - min D_a), M = 1500, no
  # clamp; min and max over the floor mask with the dots. Four dots drawn as
  # the reference does (a 3x3 ellipse outline 3 px thick: 39 px), at fixed
  # positions, never moved, drawn into the floor mask too.
  - name: normalise
    plugin: artificial_dirt_normalise
    params: {mode: reference, max_expected_response: 1500.0, dot_radius_px: 3.0, scale_dots_with_width: false, dot_shape: ellipse, dot_placement: fixed_in_mask}

  # Line removal on the camera image (floor lines converge here, but stay straight): Canny 150/200 (the
  # paper-era revision; Feb 2013: 90/170), Hough 1 px / 1 deg,
  # 80 votes, segments >= 30 px with gaps <= 10 px, removed 13 px wide.
  - name: lines
    plugin: hough_line_mask
    after: [view]
    params:
      canny_low: 150.0
      canny_high: 200.0
      canny_aperture: 3
      rho_px: 1.0
      theta_deg: 1.0
      votes: 80
      min_length_px: 30.0
      max_gap_px: 10.0
      thickness_px: 13

  # T_d = 0.15 (the paper's evaluated choice); the reference keeps hole contours
  # and every blob, however small. Blob areas use the projective mapping (m^2 per
  # camera pixel grows with distance).
  - name: threshold
    plugin: dirt_threshold
    after: [normalise, lines]
    params: {dirt_threshold: 0.15, min_area_px: 0.0, include_holes: true, pixel_area_rect: false, remove_lines: true}

  # 5 cm cells; a detection counts in the "+" of its two axes; every floor
  # inlier counts as observed (exact for the projective view; visible_view would
  # linearise it).
  - name: map
    plugin: dirt_map
    params: {cell: 0.05, footprint: cross, observations: floor_inliers, dirty_ratio: 0.25}

  # No floor mosaic here (ipa2013 has one for map.png): the mosaic stitches a view
  # through an affine approximation of world -> view pixel, which is wrong for the
  # projective camera view. map.png is drawn without the floor picture.

sinks:
  # At the end: the map for RViz / map_server (dirt_map.pgm + dirt_map.yaml), the
  # 2012 tool's text grids (<scene>-dt<T_d>-pv.map detections, -no.map observations,
  # -gt.map ground truth when labels are known) and map.png (the map, no mosaic).
  - name: map_out
    plugin: map_writer
    params: {basename: dirt_map, label_raster: filled, picture: true}

  # Each frame's world detections as JSON Lines. Like every sink it runs after all
  # nodes, so a frame is written exactly when no node skipped it (the map included).
  - name: detections_out
    plugin: detections_writer
    params: {file: detections.jsonl}
