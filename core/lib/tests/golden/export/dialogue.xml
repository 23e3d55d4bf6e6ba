<?xml version="1.0" encoding="utf-8"?>
<rhubarbResult>
  <metadata>
    <soundFile>dialogue.wav</soundFile>
    <duration>4.25</duration>
  </metadata>
  <mouthCues>
    <mouthCue start="0.00" end="0.46">X</mouthCue>
    <mouthCue start="0.46" end="0.50">C</mouthCue>
    <mouthCue start="0.50" end="0.79">D</mouthCue>
    <mouthCue start="0.79" end="0.83">H</mouthCue>
    <mouthCue start="0.83" end="0.92">B</mouthCue>
    <mouthCue start="0.92" end="1.00">A</mouthCue>
    <mouthCue start="1.00" end="1.17">B</mouthCue>
    <mouthCue start="1.17" end="1.21">E</mouthCue>
    <mouthCue start="1.21" end="1.67">F</mouthCue>
    <mouthCue start="1.67" end="1.92">E</mouthCue>
    <mouthCue start="1.92" end="2.00">A</mouthCue>
    <mouthCue start="2.00" end="2.08">E</mouthCue>
    <mouthCue start="2.08" end="2.29">B</mouthCue>
    <mouthCue start="2.29" end="2.33">C</mouthCue>
    <mouthCue start="2.33" end="2.50">H</mouthCue>
    <mouthCue start="2.50" end="2.54">C</mouthCue>
    <mouthCue start="2.54" end="2.58">B</mouthCue>
    <mouthCue start="2.58" end="2.75">G</mouthCue>
    <mouthCue start="2.75" end="2.79">B</mouthCue>
    <mouthCue start="2.79" end="3.54">X</mouthCue>
    <mouthCue start="3.54" end="3.58">B</mouthCue>
    <mouthCue start="3.58" end="4.08">C</mouthCue>
    <mouthCue start="4.08" end="4.25">X</mouthCue>
  </mouthCues>
</rhubarbResult>
