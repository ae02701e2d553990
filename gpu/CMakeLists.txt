# The CUDA megakernel renderer (filled in by the GPU work).
