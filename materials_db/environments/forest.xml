<?xml version="1.0" encoding="UTF-8"?>
<environment id="forest" name="Forest" file="hdri/forest.exr" intensity="1" tags="day nature outdoor"/>
