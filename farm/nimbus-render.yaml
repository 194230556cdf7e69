# Open Job Description job template (jobtemplate-2023-09, with task chunking): renders frames
# of a nimbus scene (.toml, .vdb, .xml nCache or .ma), one task a chunk of contiguous frames,
# each `nimbus render SCENE --frames A-B -o OUT/frame.####.exr --skip-existing` — so a re-run
# renders only the frames whose files are missing. Runs locally with `openjd run` (PyPI
# openjd-cli) and submits unchanged to a Deadline Cloud farm. docs/farm.md shows both.
specificationVersion: jobtemplate-2023-09
extensions:
  - TASK_CHUNKING
name: nimbus render {{RawParam.Scene}}
parameterDefinitions:
  - name: Scene
    type: PATH
    objectType: FILE
    dataFlow: IN
    description: The scene to render (.toml, .vdb, .xml nCache or .ma).
  - name: Frames
    type: STRING
    default: "1-24"
    description: The frames, A-B (or a comma-separated list of ranges).
  - name: ChunkSize
    type: INT
    default: 4
    minValue: 1
    description: Frames a task renders.
  - name: OutDir
    type: PATH
    objectType: DIRECTORY
    dataFlow: OUT
    description: Where frame.####.exr go.
  - name: Nimbus
    type: STRING
    default: nimbus
    description: The nimbus binary (a path, or a name on the PATH).
steps:
  - name: Render
    parameterSpace:
      taskParameterDefinitions:
        - name: Frame
          type: CHUNK[INT]
          range: "{{Param.Frames}}"
          chunks:
            defaultTaskCount: "{{Param.ChunkSize}}"
            rangeConstraint: CONTIGUOUS
    script:
      actions:
        onRun:
          command: "{{Param.Nimbus}}"
          args:
            - render
            - "{{Param.Scene}}"
            - --frames
            - "{{Task.Param.Frame}}"
            - -o
            - "{{Param.OutDir}}/frame.####.exr"
            - --skip-existing
