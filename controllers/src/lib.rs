//! Policies for the ULTRA Spine (placeholder until the controllers issue lands).
