# ipa2013: the reference behaviour of Bormann et al., "Autonomous Dirt Detection
# for Cleaning in Office Environments" (ICRA 2013), every constant as published,
# with the arithmetic of the paper-era reference implementation (autopnp revision
# 53509dd7, September 2012) throughout: its blur kernel, its border band, its mask
# erosion, its normalisation and dots, its Canny thresholds. Kept for comparison:
# graphs/default.yaml is ours.
#
#   dirtflow run graphs/ipa2013.yaml                      # on the built-in synthetic scene
#   dirtflow run graphs/ipa2013.yaml --input <folder|bag>  # on recorded data
#
#   source -> segmentation -> warp -+-> saliency -> normalise -+-> threshold -> map
#                                   +-> lines -----------------+
name: ipa2013
description: Reference behaviour of the ICRA 2013 dirt detector (RANSAC floor, fitted homography, reference saliency arithmetic, M = 1500, T_d = 0.15, line removal, "+" rasterisation)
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

  # Bird's-eye view at 300 px/m of the floor within 3 m, output the input size
  # (2.13 m x 1.60 m), homography fitted to ~100 floor samples by least squares.
  - name: warp
    plugin: birdseye_warp
    params:
      pixels_per_metre: 300.0
      max_distance: 3.0
      output_size: [0, 0]
      homography: fitted
      fit_samples: 100
      black_outside_floor: true

  # Spectral residual with the reference arithmetic: ratio 0.25, |Re| of the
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

  # Line removal beside the saliency branch: Canny 150/200 (the
  # paper-era revision; Feb 2013: 90/170), Hough 1 px / 1 deg,
  # 80 votes, segments >= 30 px with gaps <= 10 px, removed 13 px wide.
  - name: lines
    plugin: hough_line_mask
    after: [warp]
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
  # and every blob, however small.
  - name: threshold
    plugin: dirt_threshold
    after: [normalise, lines]
    params: {dirt_threshold: 0.15, min_area_px: 0.0, include_holes: true, pixel_area_rect: false, remove_lines: true}

  # 5 cm cells; a detection counts in the "+" of its two axes; every floor
  # inlier counts as observed, even outside the warped view.
  - name: map
    plugin: dirt_map
    params: {cell: 0.05, footprint: cross, observations: floor_inliers, dirty_ratio: 0.25}

  # Picture of the floor for map.png: every second bird's-eye view stitched into
  # the world at 100 px/m, the newest view on top (cheap, for people, not scored).
  - name: mosaic
    plugin: floor_mosaic
    after: [warp]
    params: {pixels_per_metre: 100.0, blend: latest, every: 2}

sinks:
  # At the end: the map for RViz / map_server (dirt_map.pgm + dirt_map.yaml), the
  # 2012 tool's text grids (<scene>-dt<T_d>-pv.map detections, -no.map observations,
  # -gt.map ground truth when labels are known) and map.png (the map over the mosaic).
  - name: map_out
    plugin: map_writer
    params: {basename: dirt_map, label_raster: filled, picture: true}

  # Each frame's world detections as JSON Lines. Like every sink it runs after all
  # nodes, so a frame is written exactly when no node skipped it (the map included).
  - name: detections_out
    plugin: detections_writer
    params: {file: detections.jsonl}
