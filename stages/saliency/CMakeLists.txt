# OpenCV contrib's saliency module is only needed by the wrapper; the top level finds the
# core OpenCV components, so find this one here.
find_package(OpenCV REQUIRED COMPONENTS saliency)

dirtflow_stage(saliency
  SOURCES spectral_residual.cpp opencv_spectral_residual.cpp saliency_settings.cpp
  DEPS opencv_saliency)
