# no_edge_padding: graphs/default.yaml without the coarse saliency's mirrored margins, at T_d 0.18:
# the default of round 14 (benchmarks/results/photo_floors, round 15).
# default: dirtflow's best graph. It starts from ipa2013 (the reference
# behaviour) with the fixes docs/algorithm.md points at; the values are
# chosen by measurement (`dirtflow eval`, see README "Accuracy") and each change
# from the reference says why.
#
#   dirtflow run graphs/default.yaml                      # on the built-in synthetic scene
#   dirtflow run graphs/default.yaml --input <folder|bag|index>
#
#   source -> segmentation -> warp -+-> saliency -> normalise -----------+
#                                   +-> saliency_fine -> normalise_fine -+-> fusion -> periodic -+
#                                   +-> lines ---------------------------------------------------+
#                                   +-> mosaic (picture of the floor)      threshold -> map <----+
name: no_edge_padding
description: dirtflow's default dirt detector (subsampled RANSAC, closed-form warp, hole-free floor mask, anti-aliased phase-only saliency at two scales, local sigma normalisation, their mean, periodic texture suppression, line removal of edge-aligned segments, filled footprints, undecided fringe cells)
threads: 0          # all cores
max_in_flight: 4    # frames in the pipeline at once: enough to keep 2 cores busy

source:
  # The built-in synthetic scene; --input replaces it with a reader for the path.
  plugin: synthetic_scene
  params: {floor: office, dirt: paper2, seed: 1}

nodes:
  # Floor by RANSAC on ~5000 strided valid points (same plane as the full cloud,
  # ~4x faster), two 2 cm refits so wall and box feet do not tilt it, each on
  # ~20000 strided points (the plane's error changes by under 0.01 deg, 3.4 ms per
  # frame instead of 7.9; stages/segmentation), and depth holes inside the floor
  # closed so they do not become black "dirt".
  - name: segmentation
    plugin: ground_segmentation
    params: {fit_subsample: stride, fit_sample_points: 5000, refit_sample_points: 20000, refine_distance: 0.02, close_holes_px: 4}

  # Bird's-eye view at 300 px/m with the exact closed-form homography (no
  # sampling, no least squares).
  - name: warp
    plugin: birdseye_warp
    params: {pixels_per_metre: 300.0, max_distance: 3.0, homography: closed_form}

  # Phase-only spectral transform (PFT: the spectral residual without the residual)
  # at 1/4 size, downscaled by area averaging (anti-aliased: fine texture and
  # sensor noise of the sharp near field do not alias into blobs), 2 blur passes.
  # Measured with `dirtflow eval` (benchmarks/results/eval/README.md, 25 scenes:
  # 5 floors x paper1/fuzz/food/stones/clean, 60 frames, with the local
  # normalisation below) at T_d 0.15: PFT + area IPA R 0.91, P 0.58, 84 % of the
  # items; PFT + bilinear R 0.90, P 0.62, 82 %; the reference arithmetic + area
  # R 0.85, P 0.64, 75 %.
  - name: saliency
    plugin: spectral_residual_saliency
    params: {variant: phase_only, image_size_ratio: 0.25, downscale: area, blur_iterations: 2, log_epsilon: 1.0e-9}

  # Local (texture-aware) normalisation instead of the artificial dots: how many
  # standard deviations each pixel stands above the ring of floor 12-27 cm around
  # it. The saliency of a bird's-eye view is far stronger in the sharp near field
  # and on grain/grooves than on the blurred far field: one global scale (the
  # dots) lets that texture through and hides faint dirt far away. 0.04 per
  # sigma: T_d 0.15 = 3.75 sigma.
  - name: normalise
    plugin: artificial_dirt_normalise
    params: {mode: local, local_window_px: 81, local_guard_px: 35, local_sigma_scale: 0.04, output: coarse_evidence}

  # The same saliency and normalisation at twice the resolution (1/2 size: 6.7 mm
  # pixels against 13 mm), for the small and faint items the coarse scale blurs
  # away, and the mean of the two scales: a spot must stand out at both, or
  # strongly at one. Measured on the photographic tuning floors
  # (benchmarks/results/photo_floors, round 13): at T_d 0.16 IPA R 0.871 / P 0.879,
  # 78.6 % of the items, 0.52 false alarms per m2, against the one-scale graph's
  # R 0.878 / P 0.880, 76.5 %, 0.57 at T_d 0.15; at equal false alarms 1.4-2.8
  # points more of the items (T_d 0.20: 76.3 % at 0.27 per m2, one scale about
  # 74.6 %). The fine scale alone (1/2 or 3/8 size) gains less (0.4-2.2). Procedural
  # floors at T_d 0.16: R 0.861 / P 0.571 / 79.5 % / 2.24 per m2 against R 0.881 /
  # P 0.576 / 79.8 % / 2.30 with one scale at 0.15. It costs ~7 ms of CPU per frame,
  # bought back by the segmentation's refit sample and the line detection at half
  # scale below.
  - name: saliency_fine
    plugin: spectral_residual_saliency
    after: [warp]
    params: {output: saliency_fine, variant: phase_only, image_size_ratio: 0.5, downscale: area, blur_iterations: 2, log_epsilon: 1.0e-9}

  - name: normalise_fine
    plugin: artificial_dirt_normalise
    params: {input: saliency_fine, output: fine_evidence, mode: local, local_window_px: 81, local_guard_px: 35, local_sigma_scale: 0.04}

  - name: fusion
    plugin: evidence_fusion
    after: [normalise, normalise_fine]
    params: {inputs: [coarse_evidence, fine_evidence], mode: mean, output: saliency_evidence}

  # Texture that repeats is not dirt: the floor's periods (tile lattice, print or
  # parquet repeat) from the autocorrelation of the bird's-eye view, and every spot
  # whose twins one period away are as strong as it is dropped (stages/periodicity).
  # Grout crossings and repeating grain made most of the false alarms on tiled and
  # printed floors. Measured on the photographic tuning floors
  # (benchmarks/results/photo_floors, T_d 0.15): IPA R 0.878 / P 0.880, 76.5 % of the
  # items, 0.57 false alarms per m2, against R 0.889 / P 0.608, 80.5 %, 2.18 without;
  # at equal false alarms 2-3 points more of the items (T_d 0.20: 73.9 % at 0.20 per m2,
  # without: 72.3 % at 0.30). Ratios 0.4-0.5 / 0.8-1.0 measured the same. Procedural
  # floors: R 0.881 / P 0.576 / 79.8 % / 2.30 per m2 against 0.882 / 0.565 / 80.1 % / 2.44.
  # A floor that does not repeat gets no period and passes unchanged.
  - name: periodic
    plugin: periodic_texture_suppression
    after: [fusion]
    params: {input: saliency_evidence, output: dirt_saliency, keep_ratio: 0.5, drop_ratio: 1.0}

  # Line removal beside the saliency branch. Lower Canny thresholds than the
  # reference (40/90 vs 90/170) find the faint tile grooves and plank seams of the
  # far field too; at least 60 px (20 cm) long, so the edges of a 6 cm item never
  # make a line; 7 px wide. Only segments with edges perpendicular to them along at
  # least half their length are lines (min_alignment 0.5): on granite, roughcast
  # and other busy floors Canny marks edges everywhere and the Hough transform
  # chains them into hundreds of random segments that painted out most of the
  # floor and the dirt on it. Measured on the photographic tuning floors
  # (benchmarks/results/photo_floors, T_d 0.15): IPA R 0.889 / P 0.608, 80.5 % of
  # the items, 2.18 false alarms per m2, against R 0.843 / P 0.602, 74.2 %, 1.92
  # without the test; at equal false alarms 5-6 points more of the items (T_d
  # 0.25: 72.3 % vs 66.9 % at 0.30 per m2); 0.7 measured the same as 0.5.
  # Procedural floors unchanged (R 0.882 / P 0.565 / 80.1 % vs 0.882 / 0.574 / 80.1 %).
  # Canny, Hough and the alignment test run on the view at half scale (the band is
  # painted at full scale): 2.7-3.1 ms per frame instead of 5.0-5.4; on the tuning
  # floors the same curve (two scales, T_d 0.15: 79.3 % of the items at 0.62 false
  # alarms per m2, against 79.3 % at 0.60 at full scale).
  - name: lines
    plugin: hough_line_mask
    after: [warp]
    params: {canny_low: 40.0, canny_high: 90.0, votes: 80, min_length_px: 60.0, max_gap_px: 10.0, thickness_px: 7, min_alignment: 0.5, detect_scale: 0.5}

  # T_d = 0.18 (4.5 sigma of the two scales' mean) with hysteresis: a blob reaches as
  # far as the evidence stays above half of T_d (extent_fraction 0.5), so a found item
  # is marked over its whole extent, not only its core. Measured on the photographic
  # tuning floors (benchmarks/results/photo_floors, round 14): IPA R 0.885 / P 0.877,
  # P at R 90 % 0.74, 78.6 % of the items, 0.48 false alarms per m2, against R 0.870 /
  # P 0.881, 0.64, 78.9 %, 0.51 without hysteresis at T_d 0.16 and 77.9 % at 0.36 at
  # 0.18: the most items within 0.5 false alarms per m2. The items against false
  # alarms lie on one curve with and without it (extent 0.75 and 0.5 measured).
  # Procedural floors: R 0.872 / P 0.578 / 77.8 % / 1.76 per m2 (one scale at T_d 0.15:
  # 0.879 / 0.572 / 80.7 % / 2.38). External contours only; every blob counts (the
  # local normalisation already rejects isolated noise; 1 vs 4 px: same or better).
  - name: threshold
    plugin: dirt_threshold
    after: [periodic, lines]
    params: {dirt_threshold: 0.18, extent_fraction: 0.5, min_area_px: 1.0, include_holes: false, remove_lines: true}

  # 5 cm cells; a detection counts in every cell its rectangle covers that was
  # observed in the same frame; a cell is observed only where a detection could
  # have happened (the warped valid view); a cell seen in fewer than 4 frames is
  # undecided (reported as not observed): at the fringe of the path one detection
  # in one or two observations made 41 % of the false cells (measured). T_c 0.5.
  - name: map
    plugin: dirt_map
    params: {cell: 0.05, footprint: filled, observations: visible_view, min_observations: 4, detections_need_observation: true, dirty_ratio: 0.5}

  # A picture of the floor for the map picture (every 2nd frame is plenty).
  - name: mosaic
    plugin: floor_mosaic
    after: [warp]
    params: {pixels_per_metre: 100.0, blend: latest, every: 2}

sinks:
  # At the end: the map for RViz / map_server (dirt_map.pgm + dirt_map.yaml), the
  # 2012 tool's text grids (<scene>-dt<T_d>-pv.map, -no.map, and -gt.map when
  # labels are known) and map.png (the map over the floor mosaic, with the labels).
  - name: map_out
    plugin: map_writer
    params: {basename: dirt_map, label_raster: filled, picture: true}

  # Each frame's world detections as JSON Lines (frames a node skipped are not written).
  - name: detections_out
    plugin: detections_writer
    params: {file: detections.jsonl}
