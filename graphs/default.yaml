# default: dirtflow's best graph. It starts from ipa2013 (the reference
# behaviour) with the fixes shared/spec/algorithm.md points at; the values are
# chosen by measurement (`dirtflow eval`, see README "Accuracy") and each change
# from the reference says why.
#
#   dirtflow run graphs/default.yaml                      # on the built-in synthetic scene
#   dirtflow run graphs/default.yaml --input <folder|bag|index>
#
#   source -> segmentation -> warp -+-> saliency -> normalise -+-> threshold -> map
#                                   +-> lines -----------------+
#                                   +-> mosaic (picture of the floor)
name: default
description: dirtflow's default dirt detector (subsampled RANSAC, closed-form warp, hole-free floor mask, normalised spectral residual, line removal, filled footprints)
threads: 0          # all cores
max_in_flight: 4    # frames in the pipeline at once: enough to keep 2 cores busy

source:
  # The built-in synthetic scene; --input replaces it with a reader for the path.
  plugin: synthetic_scene
  params: {floor: office, dirt: paper2, seed: 1}

nodes:
  # Floor by RANSAC on ~5000 strided valid points (same plane as the full cloud,
  # ~4x faster), two 2 cm refits so wall and box feet do not tilt it, and depth
  # holes inside the floor closed so they do not become black "dirt".
  - name: segmentation
    plugin: ground_segmentation
    params: {fit_subsample: stride, fit_sample_points: 5000, refine_distance: 0.02, close_holes_px: 4}

  # Bird's-eye view at 300 px/m with the exact closed-form homography (no
  # sampling, no least squares).
  - name: warp
    plugin: birdseye_warp
    params: {pixels_per_metre: 300.0, max_distance: 3.0, homography: closed_form}

  # Spectral residual with the reference arithmetic (unsquared |Re|); log guard on.
  # Measured with `dirtflow eval` (benchmarks/results/eval/README.md): the paper's
  # squared variant puts dirt far below the artificial dots: at T_d 0.15 it found
  # 15 % of the items (IPA R 0.22; 25 scenes, 40 frames). This variant, T_d 0.15,
  # T_c 50 %: IPA R 0.81, P 0.54, 65 % of items (16 scenes: 4 floors x fuzz/stones/
  # paper2/clean, 25 frames). 6 blur passes (P 0.95 but R 0.69) and ratio 0.125 /
  # 0.5 were worse. All 50 scenes, 20 frames: R 0.80, P 0.55, 61 % of items.
  - name: saliency
    plugin: spectral_residual_saliency
    params: {variant: reference, image_size_ratio: 0.25, blur_iterations: 3, log_epsilon: 1.0e-9}

  # Normalisation against four artificial dots: D / max(max D_a, M), M the
  # variant's measured default. The paper's eq. 15-17 scale (mode: paper) gives
  # the same ranking; reference mode goes with the reference variant above (eval).
  - name: normalise
    plugin: artificial_dirt_normalise
    params: {mode: reference}

  # Line removal beside the saliency branch (the paper's best system has it on).
  - name: lines
    plugin: hough_line_mask
    after: [warp]
    params: {canny_low: 90.0, canny_high: 170.0, votes: 80, min_length_px: 30.0, max_gap_px: 10.0, thickness_px: 13}

  # T_d = 0.15; external contours only and at least 4 px (1.3 mm x 1.3 mm...
  # single noise pixels are not dirt).
  - name: threshold
    plugin: dirt_threshold
    after: [normalise, lines]
    params: {dirt_threshold: 0.15, min_area_px: 4.0, include_holes: false, remove_lines: true}

  # 5 cm cells; a detection counts in every cell its rectangle covers; a cell is
  # observed only where a detection could have happened (the warped valid view).
  # T_c 0.5 (eval, the same 16 scenes, T_d 0.15): wood/tile texture is salient in
  # fewer frames than dirt; T_c 0.25 gave R 0.87, P 0.36, T_c 0.5 R 0.81, P 0.54.
  - name: map
    plugin: dirt_map
    params: {cell: 0.05, footprint: filled, observations: visible_view, dirty_ratio: 0.5}

  # A picture of the floor for the map picture (every 2nd frame is plenty).
  - name: mosaic
    plugin: floor_mosaic
    after: [warp]
    params: {pixels_per_metre: 100.0, blend: latest, every: 2}

sinks:
  # At the end: the map for RViz / map_server (dirt_map.pgm + dirt_map.yaml), the
  # 2012 tool's text grids (<scene>-dt0.15-pv.map, -no.map, and -gt.map when
  # labels are known) and map.png (the map over the floor mosaic, with the labels).
  - name: map_out
    plugin: map_writer
    params: {basename: dirt_map, dirt_threshold_label: "0.15", label_raster: filled, picture: true}

  # Each frame's world detections as JSON Lines (frames a node skipped are not written).
  - name: detections_out
    plugin: detections_writer
    params: {file: detections.jsonl}
