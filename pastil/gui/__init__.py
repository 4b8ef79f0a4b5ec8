"""What a person sees and does: the overlays of an execution (:mod:`~pastil.gui.views`), the live viewer of
``--gui`` (:mod:`~pastil.gui.viewer`), replays to GIF or MP4 (:mod:`~pastil.gui.replay`, ``pastil render``) and
teaching by hand (:mod:`~pastil.gui.teach`, ``pastil teach``)."""
