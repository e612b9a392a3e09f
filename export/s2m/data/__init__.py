"""The corpus: the synthetic three-party sessions (synth, the behavior model, speech by tts), real recordings imported
(importer), samples for training (build, dataset, splits), the app's sample conversation, and files written whole."""
