"""Synthetic data for the recognition classifiers: the twin's replacement of the paper's Isaac Sim.

A data set is a folder with a ``manifest.json`` and HDF5 shards of labelled images of chess
positions, rendered headless from a piece-pool scene (:func:`twin.scenes.pool.pose_pool`)
with every scene and sensor parameter randomized per image and recorded in the labels.

Modules, in the order a sample is made:

* :mod:`~twin.datagen.positions`: the positions (from PGN files, or seeded self-play) and splits;
* :mod:`~twin.datagen.randomize`: the per-image parameters, drawn from a seed (no MuJoCo);
* :mod:`~twin.datagen.props`: what the generator adds to the scene (table and wall materials,
  distractor objects);
* :mod:`twin.kinematics.camera_rig` (outside this package): the arm configuration that puts the
  hand camera at a jittered view;
* :mod:`~twin.datagen.apply`: the parameters written into the compiled model;
* :mod:`~twin.datagen.frames`: one RGB and one segmentation render per image;
* :mod:`~twin.datagen.visibility`: how much of each piece is hidden;
* :mod:`twin.scenes.sensor` (the capture model): exposure, blur and noise;
* :mod:`~twin.datagen.codec`: JPEG / PNG encoding of the images, labels and depth;
* :mod:`~twin.datagen.sample`: all of the above for one index;
* :mod:`~twin.datagen.shards` / :mod:`~twin.datagen.manifest`: storage, with each shard's
  record (samples, bytes, SHA-256) checked by :mod:`~twin.datagen.integrity`;
* :mod:`~twin.datagen.run`: worker processes, resume, progress;
* :mod:`~twin.datagen.reader`: streaming access, crops cut on read;
* :mod:`~twin.datagen.stats`, :mod:`~twin.datagen.preview`, :mod:`~twin.datagen.export`: tools.

The paper's real sets, for fine-tuning and testing:

* :mod:`twin.core.piece_square_protocol` (outside this package): the supplement's 160-photo
  protocol as data (layouts, rotations, names, subsets D / R / S, key-square splits);
* :mod:`~twin.datagen.real_set`: renders it (and the game set G) into resumable folders, in the
  domain of :mod:`~twin.datagen.real_domain` (one the synthetic set does not cover), with the
  photo names of :mod:`~twin.datagen.real_names` and the renderer of
  :mod:`~twin.datagen.real_render`;
* :mod:`twin.perception.photo_set` (outside this package): reads such a folder, or a user's own
  photos, into crops.

The layout of a data set is described in ``docs/datagen.md``.
"""
