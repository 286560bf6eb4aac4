"""The arms: one manipulator interface (:mod:`.base`) and its implementations."""
