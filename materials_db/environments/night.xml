<?xml version="1.0" encoding="UTF-8"?>
<environment id="night" name="Night" file="hdri/night.exr" intensity="1" tags="night outdoor"/>
