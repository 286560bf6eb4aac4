# Drake model directives written by the pointing system (Grossman & Taylor, AIM-274)
# for the structure at WORLD: one frame a node, in the model instance pointing;
# lengths in metres, rotations as roll, pitch, yaw in degrees.
# Load: ProcessModelDirectives(LoadModelDirectives(path), plant, Parser(plant))
directives:
- add_model_instance:
    name: pointing
- add_frame:
    name: pointing::BRACKET
    X_PF:
      base_frame: world
      translation: [0.508, 1.016, 0]
      rotation: !Rpy { deg: [0, 0, 0] }
- add_frame:
    name: pointing::BRACKET_BORE
    X_PF:
      base_frame: pointing::BRACKET
      translation: [0.12954, 0.0508, 0]
      rotation: !Rpy { deg: [180, 0, 0] }
- add_frame:
    name: pointing::BRACKET_HANDLE
    X_PF:
      base_frame: pointing::BRACKET
      translation: [0, 0, 0]
      rotation: !Rpy { deg: [180, 0, 0] }
- add_frame:
    name: pointing::BEAM
    X_PF:
      base_frame: world
      translation: [0.254, 1.524, 0]
      rotation: !Rpy { deg: [0, 0, 30] }
- add_frame:
    name: pointing::BEAM_BORE
    X_PF:
      base_frame: pointing::BEAM
      translation: [0, 0.0381, 0.1524]
      rotation: !Rpy { deg: [25, 90, 0] }
- add_frame:
    name: pointing::BEAM_MARK
    X_PF:
      base_frame: world
      translation: [0.3048, 1.5494, 0.0127]
      rotation: !Rpy { deg: [0, 0, -45] }
- add_frame:
    name: pointing::BOLT
    X_PF:
      base_frame: world
      translation: [0.762, 1.27, 0.127]
      rotation: !Rpy { deg: [180, 0, 180] }
