<?xml version="1.0" encoding="UTF-8"?>
<environment id="e_train" file="hdri/e_train.hdr" tags="outdoor" pool="train"/>
