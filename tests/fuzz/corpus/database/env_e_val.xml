<?xml version="1.0" encoding="UTF-8"?>
<environment id="e_val" file="hdri/e_val.hdr" tags="outdoor" pool="val"/>
